#include "mvf/recon/camera_mask.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

// How far a point of the scene seen at `pixel` of frame a moves into frame b: the least over
// depths from half to twice `depth_m` and at infinity (a depth behind b counts as moved).
double LeastSceneFlow(const Camera& camera, const Rigid3d& b_from_a, const Eigen::Vector2d& pixel, double depth_m) {
  const Eigen::Vector3d ray = camera.PixelToRay(pixel);
  double least = std::numeric_limits<double>::infinity();
  for (const double depth : {0.5 * depth_m, depth_m, 2 * depth_m}) {
    const Eigen::Vector3d p = b_from_a * (depth * ray);
    if (p.z() > 1e-6) least = std::min(least, (camera.Project(p) - pixel).norm());
  }
  const Eigen::Vector3d direction = b_from_a.rotation * ray;
  if (direction.z() > 1e-6) least = std::min(least, (camera.Project(direction) - pixel).norm());
  return least;
}

// Sets `mask`'s pixels to 0 in the cells (of `cell` pixels) where `cells` is not 0, and there
// only where `within` (empty: everywhere) is not 0.
void ClearCells(const cv::Mat& cells, double cell, const cv::Mat& within, cv::Mat* mask) {
  for (int y = 0; y < mask->rows; ++y) {
    std::uint8_t* row = mask->ptr<std::uint8_t>(y);
    const std::uint8_t* rigid = cells.ptr<std::uint8_t>(std::min(cells.rows - 1, static_cast<int>(y / cell)));
    const std::uint8_t* inside = within.empty() ? nullptr : within.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask->cols; ++x) {
      if (rigid[std::min(cells.cols - 1, static_cast<int>(x / cell))] && (!inside || inside[x])) row[x] = 0;
    }
  }
}

// Up to constancy_frames indexes of `num_images` frames, spread evenly over the capture.
std::vector<int> SpreadFrames(int num_images, const CameraMaskOptions& options) {
  const int count = std::min(options.constancy_frames, num_images);
  std::vector<int> frames(count);
  for (int k = 0; k < count; ++k) {
    frames[k] = static_cast<int>(static_cast<std::size_t>(k) * (num_images - 1) / std::max(1, count - 1));
  }
  return frames;
}

double DescriptorCosine(const FrameFeatures& a, int i, const FrameFeatures& b, int j) {
  const std::int32_t dot = DescriptorDot(a.descriptors.ptr<std::int16_t>(i), b.descriptors.ptr<std::int16_t>(j));
  return dot * static_cast<double>(a.inverse_norms[i]) * b.inverse_norms[j];
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(CameraMaskOptions, enabled, max_flow_px, min_descriptor_cosine, min_scene_flow_px, cell_px, min_pairs, min_pair_share, trim_to_pixels, trim_max_range, trim_relative_range, trim_margin_px, max_constant_range, constancy_frames)

bool CameraMaskOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("max_flow_px", max_flow_px, 0.0, 20.0)
      .InOpenClosed("min_descriptor_cosine", min_descriptor_cosine, 0.0, 1.0)
      .Greater("min_scene_flow_px", min_scene_flow_px, 0)
      .InRange("cell_px", cell_px, 4.0, 64.0)
      .AtLeast("min_pairs", min_pairs, 1)
      .InRange("min_pair_share", min_pair_share, 0.0, 1.0)
      .AtLeast("trim_max_range", trim_max_range, 0)
      .InRange("trim_relative_range", trim_relative_range, 0.0, 1.0)
      .InRange("trim_margin_px", trim_margin_px, 0.0, 32.0)
      .AtLeast("max_constant_range", max_constant_range, 0)
      .AtLeast("constancy_frames", constancy_frames, 2);
}

CameraMaskResult FindRigidToCamera(const std::vector<FrameFeatures>& features, const Camera& camera,
                                   const std::vector<Rigid3d>& kinematic, const std::vector<ImagePair>& pairs,
                                   const CameraMaskOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(features.size() == kinematic.size());
  CameraMaskResult result;
  const double scale = ImageScale(camera);
  const double cell = options.cell_px * scale, radius = options.max_flow_px * scale;
  const int cols = static_cast<int>(std::ceil(camera.width / cell)), rows = static_cast<int>(std::ceil(camera.height / cell));
  result.cells = rows * cols;
  if (!options.enabled) return result;
  auto cell_of = [&](const Eigen::Vector2d& pixel) {
    const int c = std::clamp(static_cast<int>(pixel.x() / cell), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(pixel.y() / cell), 0, rows - 1);
    return r * cols + c;
  };
  // Per pair: the cells where the motion could tell (1) and where features stayed in place (2).
  std::vector<std::vector<std::uint8_t>> seen(pairs.size());
  std::vector<int> static_matches(pairs.size(), 0);
  tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t p) {
    const ImagePair& pair = pairs[p];
    const FrameFeatures &a = features[pair.a], &b = features[pair.b];
    const Rigid3d b_from_a = kinematic[pair.b].Inverse() * kinematic[pair.a];
    std::vector<std::uint8_t>& state = seen[p];
    state.assign(rows * cols, 0);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const Eigen::Vector2d centre((c + 0.5) * cell, (r + 0.5) * cell);
        if (LeastSceneFlow(camera, b_from_a, centre, pair.depth_m) >= options.min_scene_flow_px * scale) {
          state[r * cols + c] = 1;
        }
      }
    }
    if (std::find(state.begin(), state.end(), 1) == state.end()) return;
    // b's keypoints by row, for the ones near each of a's.
    std::vector<int> by_y(b.keypoints.size());
    std::iota(by_y.begin(), by_y.end(), 0);
    std::sort(by_y.begin(), by_y.end(), [&](int i, int j) { return b.keypoints[i].y() < b.keypoints[j].y(); });
    for (std::size_t i = 0; i < a.keypoints.size(); ++i) {
      const Eigen::Vector2d& u = a.keypoints[i];
      const int at = cell_of(u);
      if (state[at] == 0) continue;
      auto first = std::lower_bound(by_y.begin(), by_y.end(), u.y() - radius,
                                    [&](int j, double y) { return b.keypoints[j].y() < y; });
      for (auto k = first; k != by_y.end() && b.keypoints[*k].y() <= u.y() + radius; ++k) {
        if ((b.keypoints[*k] - u).norm() > radius) continue;
        if (DescriptorCosine(a, static_cast<int>(i), b, *k) < options.min_descriptor_cosine) continue;
        state[at] = 2;
        ++static_matches[p];
        break;
      }
    }
  });
  std::vector<int> eligible(rows * cols, 0), stayed(rows * cols, 0);
  std::vector<cv::Mat> frame_stayed(features.size());  // per frame, its pairs' cells where features stayed
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    bool used = false;
    for (const int f : {pairs[p].a, pairs[p].b}) {
      if (frame_stayed[f].empty()) frame_stayed[f] = cv::Mat(rows, cols, CV_8U, cv::Scalar(0));
    }
    for (int k = 0; k < rows * cols; ++k) {
      eligible[k] += seen[p][k] > 0;
      stayed[k] += seen[p][k] == 2;
      used = used || seen[p][k] > 0;
      if (seen[p][k] == 2) {
        frame_stayed[pairs[p].a].data[k] = 255;
        frame_stayed[pairs[p].b].data[k] = 255;
      }
    }
    result.pairs_used += used;
    result.static_matches += static_matches[p];
  }
  cv::Mat rigid(rows, cols, CV_8U, cv::Scalar(0));
  for (int k = 0; k < rows * cols; ++k) {
    if (stayed[k] >= options.min_pairs && stayed[k] >= options.min_pair_share * eligible[k]) rigid.data[k] = 255;
  }
  result.rigid_cells = cv::countNonZero(rigid);
  if (result.rigid_cells == 0) return result;
  // Each frame's mask: the rigid cells where its own pairs saw features stay, grown by a cell
  // (features on the rim see both the rig and the scene); the capture's: all rigid cells, grown.
  // (Each connected part of the rigid cells in every frame where any of its cells stayed masked
  // more and fitted the poses worse: gripper 0.044 -> 0.052 deg aligned median, seed 1.)
  CameraMasks& masks = result.masks;
  masks.cell_px = cell;
  const cv::Mat grow = cv::Mat::ones(3, 3, CV_8U);
  masks.frame_cells.resize(features.size());
  for (std::size_t f = 0; f < features.size(); ++f) {
    masks.frame_cells[f] = cv::Mat(rows, cols, CV_8U, cv::Scalar(0));
    if (!frame_stayed[f].empty()) cv::dilate(rigid & frame_stayed[f], masks.frame_cells[f], grow);
  }
  cv::Mat capture_cells;
  cv::dilate(rigid, capture_cells, grow);
  masks.capture = cv::Mat(camera.height, camera.width, CV_8U, cv::Scalar(255));
  ClearCells(capture_cells, cell, cv::Mat(), &masks.capture);
  return result;
}

double CameraMasks::MaskedShare() const {
  return Empty() ? 0.0 : 1.0 - cv::countNonZero(capture) / static_cast<double>(capture.total());
}

cv::Mat CameraMasks::Frame(int frame) const {
  if (Empty()) return cv::Mat();
  cv::Mat mask = given.empty() ? cv::Mat(capture.size(), CV_8U, cv::Scalar(255)) : given.clone();
  if (!frame_cells.empty()) ClearCells(frame_cells[frame], cell_px, rig_pixels, &mask);
  return mask;
}

void TrimToConstantPixels(const std::vector<cv::Mat>& images, const Camera& camera, const CameraMaskOptions& options,
                          CameraMasks* masks) {
  if (masks->Empty() || masks->frame_cells.empty() || !options.trim_to_pixels || images.size() < 2) return;
  const cv::Size size = masks->capture.size();
  const cv::Rect box = cv::boundingRect(masks->capture == 0);
  if (box.area() == 0) return;
  const double scale = ImageScale(camera);
  const std::vector<int> sampled = SpreadFrames(static_cast<int>(images.size()), options);
  const int count = static_cast<int>(sampled.size());
  for (const int f : sampled) {
    if (images[f].size() != size) return;
  }
  std::vector<cv::Mat> greys(count);  // the box of each sampled frame, grey, smoothed over 5 x 5
  tbb::parallel_for(0, count, [&](int k) {
    cv::cvtColor(images[sampled[k]](box), greys[k], cv::COLOR_BGR2GRAY);
    greys[k].convertTo(greys[k], CV_32F);
    cv::blur(greys[k], greys[k], cv::Size(5, 5));
  });
  // Per pixel, the grey range over the sampled frames whose cell there holds something rigid to
  // the camera (a backdrop is rigid in some frames only).
  cv::Mat low(box.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
  cv::Mat high(box.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::lowest()));
  cv::Mat frames_seen(box.size(), CV_8U, cv::Scalar(0));
  for (int k = 0; k < count; ++k) {
    cv::Mat in_cells(size, CV_8U, cv::Scalar(255));
    ClearCells(masks->frame_cells[sampled[k]], masks->cell_px, cv::Mat(), &in_cells);
    const cv::Mat rigid = in_cells(box) == 0;
    cv::Mat(cv::min(low, greys[k])).copyTo(low, rigid);
    cv::Mat(cv::max(high, greys[k])).copyTo(high, rigid);
    cv::add(frames_seen, cv::Scalar(1), frames_seen, rigid);
  }
  // Constant: within the absolute and the relative tolerance (an exposure that changes along the
  // capture scales the rig's grey levels); seen in fewer than two frames: kept, as it cannot tell.
  const cv::Mat range = high - low;
  const cv::Mat tolerance = (high + low) * (0.5 * options.trim_relative_range) + options.trim_max_range;
  const cv::Mat found = masks->capture(box) == 0;
  cv::Mat rig = ((range <= tolerance) | (frames_seen < 2)) & found;
  auto disc = [](int radius) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1}); };
  cv::morphologyEx(rig, rig, cv::MORPH_CLOSE, disc(std::max(1, static_cast<int>(std::lround(2 * scale)))));
  const int margin = static_cast<int>(std::lround(options.trim_margin_px * scale));
  if (margin > 0) cv::dilate(rig, rig, disc(margin));
  rig &= found;
  masks->rig_pixels = cv::Mat(size, CV_8U, cv::Scalar(0));
  rig.copyTo(masks->rig_pixels(box));
  masks->capture.setTo(255);
  masks->capture.setTo(0, masks->rig_pixels);
}

void AddConstantPixels(const std::vector<cv::Mat>& images, const CameraMaskOptions& options, CameraMasks* masks) {
  if (masks->Empty() || options.max_constant_range <= 0 || images.size() < 2) return;
  const cv::Size size = masks->capture.size();
  const cv::Size small((size.width + 3) / 4, (size.height + 3) / 4);
  // The grey range of each pixel over frames spread over the capture.
  cv::Mat low(small, CV_8U, cv::Scalar(255)), high(small, CV_8U, cv::Scalar(0));
  for (const int f : SpreadFrames(static_cast<int>(images.size()), options)) {
    const cv::Mat& image = images[f];
    if (image.size() != size) return;
    cv::Mat grey, reduced;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, reduced, small, 0, 0, cv::INTER_AREA);
    low = cv::min(low, reduced);
    high = cv::max(high, reduced);
  }
  cv::Mat constant = (high - low) <= options.max_constant_range;
  // Joined to what the features found: the parts of the constant pixels that touch it.
  cv::Mat found_small;
  cv::resize(masks->capture == 0, found_small, small, 0, 0, cv::INTER_NEAREST);
  cv::Mat parts;
  const int num_parts = cv::connectedComponents(constant | found_small, parts, 8, CV_32S);
  std::vector<char> joined(num_parts, 0);
  for (int y = 0; y < small.height; ++y) {
    for (int x = 0; x < small.width; ++x) {
      if (found_small.at<std::uint8_t>(y, x)) joined[parts.at<int>(y, x)] = 1;
    }
  }
  cv::Mat rigid_small(small, CV_8U, cv::Scalar(0));
  for (int y = 0; y < small.height; ++y) {
    for (int x = 0; x < small.width; ++x) {
      const int part = parts.at<int>(y, x);
      if (part > 0 && joined[part] && constant.at<std::uint8_t>(y, x)) rigid_small.at<std::uint8_t>(y, x) = 255;
    }
  }
  cv::dilate(rigid_small, rigid_small, cv::Mat::ones(3, 3, CV_8U));
  cv::Mat rigid;
  cv::resize(rigid_small, rigid, size, 0, 0, cv::INTER_NEAREST);
  if (masks->given.empty()) masks->given = cv::Mat(size, CV_8U, cv::Scalar(255));
  masks->given.setTo(0, rigid);
  masks->capture.setTo(0, rigid);
}

void DropStaticMatches(const FrameFeatures& a, const FrameFeatures& b, const Camera& camera, const Rigid3d& world_from_a,
                       const Rigid3d& world_from_b, double depth_m, const CameraMaskOptions& options,
                       std::vector<std::pair<int, int>>* matches) {
  if (!options.enabled) return;
  const double scale = ImageScale(camera);
  const Rigid3d b_from_a = world_from_b.Inverse() * world_from_a;
  std::erase_if(*matches, [&](const std::pair<int, int>& match) {
    const Eigen::Vector2d& u = a.keypoints[match.first];
    return (b.keypoints[match.second] - u).norm() <= options.max_flow_px * scale &&
           LeastSceneFlow(camera, b_from_a, u, depth_m) >= options.min_scene_flow_px * scale;
  });
}

FrameFeatures FeaturesInMask(const FrameFeatures& features, const cv::Mat& mask) {
  THROW_CHECK(mask.type() == CV_8U);
  std::vector<int> kept;
  for (std::size_t i = 0; i < features.keypoints.size(); ++i) {
    const int x = std::clamp(static_cast<int>(std::lround(features.keypoints[i].x())), 0, mask.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(features.keypoints[i].y())), 0, mask.rows - 1);
    if (mask.at<std::uint8_t>(y, x)) kept.push_back(static_cast<int>(i));
  }
  if (kept.size() == features.keypoints.size()) return features;
  FrameFeatures out;
  out.descriptors = cv::Mat(static_cast<int>(kept.size()), features.descriptors.cols, features.descriptors.type());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    out.keypoints.push_back(features.keypoints[kept[k]]);
    features.descriptors.row(kept[k]).copyTo(out.descriptors.row(static_cast<int>(k)));
    out.inverse_norms.push_back(features.inverse_norms[kept[k]]);
    out.colors.push_back(features.colors[kept[k]]);
  }
  return out;
}

}  // namespace mvf
