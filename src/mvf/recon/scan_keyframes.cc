#include "mvf/recon/scan_keyframes.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <tbb/parallel_for.h>

#include "mvf/geometry/pnp.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

cv::Mat Grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// The variance of the Laplacian at half resolution (above the pixel noise): higher is sharper.
double Sharpness(const cv::Mat& image) {
  if (image.empty()) return 0;
  cv::Mat half, laplacian;
  cv::pyrDown(Grey(image), half);
  cv::Laplacian(half, laplacian, CV_32F);
  cv::Scalar mean, deviation;
  cv::meanStdDev(laplacian, mean, deviation);
  return deviation[0] * deviation[0];
}

// 2D-3D correspondences of one frame: the world points and the pixels they were followed to.
struct FollowedPoints {
  std::vector<cv::Point3f> world;
  std::vector<cv::Point2f> pixels;
};

// Lucas-Kanade's window and pyramid levels, and an image's pyramid for it (with derivatives,
// made once per image: a keyframe's serves every frame followed from it).
const cv::Size kFlowWindow(21, 21);
constexpr int kFlowLevels = 3;

std::vector<cv::Mat> FlowPyramid(const cv::Mat& image) {
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(Grey(image), pyramid, kFlowWindow, kFlowLevels);
  return pyramid;
}

// The sparse points `points` that keyframe `key` observes, followed from its image into frame
// `frame`'s (both as FlowPyramid) by Lucas-Kanade, started where `guess` projects them; kept where
// the flow back lands within max_flow_error_px and on the scene (`scene`, 255; empty: everywhere).
// A point already `taken` (from the other keyframe) is skipped.
void Follow(const std::vector<cv::Mat>& key_pyramid, const std::vector<cv::Mat>& frame_pyramid, const Camera& camera,
            const Rigid3d& world_from_key,
            const Rigid3d& guess, const std::vector<int>& points, const SparseVisibility& visibility,
            const cv::Mat& scene, const ScanKeyframeOptions& options, std::vector<char>* taken,
            FollowedPoints* found) {
  const Rigid3d key_from_world = world_from_key.Inverse(), frame_from_world = guess.Inverse();
  std::vector<int> ids;
  std::vector<cv::Point2f> from, to;
  for (const int p : points) {
    if ((*taken)[p]) continue;
    const Eigen::Vector3d world = visibility.points[p].cast<double>();
    const Eigen::Vector3d in_key = key_from_world * world, in_frame = frame_from_world * world;
    if (in_key.z() <= 0 || in_frame.z() <= 0) continue;
    const Eigen::Vector2d a = camera.Project(in_key), b = camera.Project(in_frame);
    if (!camera.InImage(a) || !camera.InImage(b)) continue;
    ids.push_back(p);
    from.emplace_back(static_cast<float>(a.x()), static_cast<float>(a.y()));
    to.emplace_back(static_cast<float>(b.x()), static_cast<float>(b.y()));
  }
  // An even share of them, at most max_followed_points (Lucas-Kanade's cost is per point).
  if (static_cast<int>(ids.size()) > options.max_followed_points) {
    const double stride = static_cast<double>(ids.size()) / options.max_followed_points;
    std::size_t kept = 0;
    for (int k = 0; k < options.max_followed_points; ++k) {
      const std::size_t at = static_cast<std::size_t>(k * stride);
      ids[kept] = ids[at];
      from[kept] = from[at];
      to[kept] = to[at];
      ++kept;
    }
    ids.resize(kept);
    from.resize(kept);
    to.resize(kept);
  }
  if (ids.empty()) return;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<unsigned char> status, back_status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(key_pyramid, frame_pyramid, from, to, status, error, kFlowWindow, kFlowLevels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back = from;
  cv::calcOpticalFlowPyrLK(frame_pyramid, key_pyramid, to, back, back_status, error, kFlowWindow, kFlowLevels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  const double max_error_squared = options.max_flow_error_px * options.max_flow_error_px;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (!status[k] || !back_status[k]) continue;
    const cv::Point2f drift = back[k] - from[k];
    if (drift.dot(drift) > max_error_squared) continue;
    const Eigen::Vector2d pixel(to[k].x, to[k].y);
    if (!camera.InImage(pixel)) continue;
    if (!scene.empty() && scene.at<unsigned char>(cvRound(pixel.y()), cvRound(pixel.x())) != 255) continue;
    (*taken)[ids[k]] = 1;
    const Eigen::Vector3f& world = visibility.points[ids[k]];
    found->world.emplace_back(world.x(), world.y(), world.z());
    found->pixels.push_back(to[k]);
  }
}

std::string FormatFrames(int a, int b) {
  return a == b ? "keyframe " + std::to_string(a) : "keyframes " + std::to_string(a) + " and " + std::to_string(b);
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(ScanKeyframeOptions, enabled, min_baseline_m, min_rotation_deg, max_followed_points,
                        min_tracked_points, max_flow_error_px, max_reprojection_px, max_correction_sigmas)

bool ScanKeyframeOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("min_baseline_m", min_baseline_m, 0)
      .Greater("min_rotation_deg", min_rotation_deg, 0)
      .AtLeast("min_tracked_points", min_tracked_points, 6)
      .AtLeast("max_followed_points", max_followed_points, min_tracked_points)
      .Greater("max_flow_error_px", max_flow_error_px, 0)
      .Greater("max_reprojection_px", max_reprojection_px, 0)
      .Greater("max_correction_sigmas", max_correction_sigmas, 0);
}

std::vector<int> SelectScanKeyframes(const std::vector<Rigid3d>& world_from_camera, const std::vector<cv::Mat>& images,
                                     const ScanKeyframeOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(images.empty() || images.size() == world_from_camera.size());
  const int n = static_cast<int>(world_from_camera.size());
  std::vector<int> keyframes;
  if (!options.enabled || n <= 2) {
    keyframes.resize(n);
    std::iota(keyframes.begin(), keyframes.end(), 0);
    return keyframes;
  }
  std::vector<double> sharpness(n, -1);  // made when first compared
  const auto sharp = [&](int frame) {
    if (sharpness[frame] < 0) sharpness[frame] = images.empty() ? 0 : Sharpness(images[frame]);
    return sharpness[frame];
  };
  keyframes.push_back(0);
  for (int i = 1; i < n - 1; ++i) {
    const int last = keyframes.back();
    const auto moved = [&](int frame, double factor) {
      return MovedFrom(world_from_camera[last], world_from_camera[frame], factor * options.min_baseline_m,
                       factor * options.min_rotation_deg);
    };
    if (!moved(i, 1)) continue;
    int best = i;
    for (int j = last + 1; j < i; ++j) {
      if (moved(j, 0.5) && sharp(j) > sharp(best)) best = j;
    }
    keyframes.push_back(best);
    i = best;  // the next candidates are measured from it
  }
  keyframes.push_back(n - 1);
  return keyframes;
}

CaptureSubset KeepFrames(const Capture& capture, const std::vector<cv::Mat>& images, const std::vector<int>& frames) {
  THROW_CHECK(images.size() == capture.frames.size());
  CaptureSubset kept{capture, {}};
  kept.capture.frames.clear();
  for (const int f : frames) {
    kept.capture.frames.push_back(capture.frames.at(f));
    kept.images.push_back(images[f]);
  }
  return kept;
}

RefinedPoses RefineScanKeyframes(const PoseRefiner& refiner, const PoseRefinerInput& input,
                                 const ScanKeyframeOptions& options) {
  THROW_CHECK_OPTIONS(options);
  const Capture& capture = input.capture;
  const int n = static_cast<int>(capture.frames.size());
  const std::vector<Rigid3d> kinematic = capture.WorldFromCameras();
  // Following needs the images; without them every frame is refined.
  if (static_cast<int>(input.images.size()) != n) return refiner.Refine(input);
  const std::vector<int> keyframes = SelectScanKeyframes(kinematic, input.images, options);
  if (static_cast<int>(keyframes.size()) == n) return refiner.Refine(input);

  const CaptureSubset keyframe_capture = KeepFrames(capture, input.images, keyframes);
  std::optional<SharedSift> keyframe_sift;
  if (input.sift) keyframe_sift.emplace(*input.sift, std::vector<std::size_t>(keyframes.begin(), keyframes.end()));
  RefinedPoses sub = refiner.Refine({keyframe_capture.capture, keyframe_capture.images,
                                     keyframe_sift ? &*keyframe_sift : nullptr, input.work_folder, input.progress,
                                     keyframes});
  Timer timer;

  // The keyframes' results in capture order; the frames between them observe nothing.
  RefinedPoses all;
  all.world_from_camera = kinematic;
  all.kinematic_camera_from_camera = sub.kinematic_camera_from_camera;
  all.visibility.points = std::move(sub.visibility.points);
  for (std::vector<int>& observers : sub.visibility.frames) {
    for (int& frame : observers) frame = keyframes[frame];
    all.visibility.frames.push_back(std::move(observers));
  }
  all.depth_ranges.assign(n, {0.0, 0.0});
  all.sparse_points = std::move(sub.sparse_points);
  all.frames.resize(n);
  all.pose_accuracy = sub.pose_accuracy;
  all.camera_masks = sub.camera_masks;
  if (!sub.camera_masks.frame_cells.empty()) all.camera_masks.frame_cells.assign(n, cv::Mat());
  std::vector<int> previous(n), next(n);  // each frame's keyframes (positions in `keyframes`)
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const int f = keyframes[k];
    all.world_from_camera[f] = sub.world_from_camera[k];
    all.depth_ranges[f] = sub.depth_ranges[k];
    all.frames[f] = sub.frames[k];
    const int end = k + 1 < keyframes.size() ? keyframes[k + 1] : n;
    for (int g = f; g < end; ++g) {
      previous[g] = static_cast<int>(k);
      next[g] = g == f ? static_cast<int>(k) : static_cast<int>(k + 1);
      if (!sub.camera_masks.frame_cells.empty()) all.camera_masks.frame_cells[g] = sub.camera_masks.frame_cells[k];
    }
  }

  // Each keyframe's own arm error (bundle_adjustment.h's delta: world_from_camera = kinematic *
  // delta * hand_eye), and its image's pyramid and points.
  const Rigid3d hand_eye = sub.kinematic_camera_from_camera.value_or(Rigid3d());
  const Rigid3d eye_from_hand = hand_eye.Inverse();
  std::vector<std::optional<Rigid3d>> deltas(keyframes.size());
  std::vector<std::vector<cv::Mat>> key_pyramids(keyframes.size());
  std::vector<std::vector<int>> key_points(keyframes.size());
  std::vector<int> position(n, -1);
  for (std::size_t k = 0; k < keyframes.size(); ++k) position[keyframes[k]] = static_cast<int>(k);
  for (std::size_t p = 0; p < all.visibility.frames.size(); ++p) {
    for (const int frame : all.visibility.frames[p]) key_points[position[frame]].push_back(static_cast<int>(p));
  }
  tbb::parallel_for(std::size_t{0}, keyframes.size(), [&](std::size_t k) {
    const int f = keyframes[k];
    if (!all.frames[f].registered) return;
    deltas[k] = kinematic[f].Inverse() * all.world_from_camera[f] * eye_from_hand;
    key_pyramids[k] = FlowPyramid(input.images[f]);
  });

  const std::vector<Camera> cameras = capture.Cameras();
  const std::optional<PoseAccuracy> accuracy =
      all.pose_accuracy ? std::optional<PoseAccuracy>(all.pose_accuracy->used) : std::nullopt;
  std::atomic<int> tracked{0}, interpolated{0}, left_out{0};
  tbb::parallel_for(0, n, [&](int f) {
    if (position[f] >= 0) return;
    const int a = previous[f], b = next[f];
    FrameRegistration& registration = all.frames[f];
    registration.keyframe = false;
    const std::string between = FormatFrames(keyframes[a], keyframes[b]);
    if (!deltas[a] && !deltas[b]) {
      registration.registered = false;
      registration.note = "between " + between + ", which were left out";
      ++left_out;
      return;
    }
    // The arm error interpolated between the neighbours' (one where the other was left out).
    const double fraction = static_cast<double>(f - keyframes[a]) / (keyframes[b] - keyframes[a]);
    const Rigid3d delta = !deltas[a] ? *deltas[b] : !deltas[b] ? *deltas[a] : Interpolate(*deltas[a], *deltas[b], fraction);
    const Rigid3d guess = kinematic[f] * delta * hand_eye;
    const std::vector<cv::Mat> pyramid = FlowPyramid(input.images[f]);
    const cv::Mat scene = all.camera_masks.Frame(f);
    std::vector<char> taken(all.visibility.points.size(), 0);
    FollowedPoints found;
    // The nearer keyframe first: a point both see is followed from it.
    const bool a_first = f - keyframes[a] <= keyframes[b] - f;
    for (const int k : a_first ? std::vector<int>{a, b} : std::vector<int>{b, a}) {
      if (!deltas[k]) continue;
      Follow(key_pyramids[k], pyramid, cameras[f], all.world_from_camera[keyframes[k]], guess, key_points[k], all.visibility,
             scene, options, &taken, &found);
    }
    std::optional<Rigid3d> pose;
    std::ostringstream note;
    note.precision(3);
    const PnpRansacOptions pnp{options.max_reprojection_px, 200, options.min_tracked_points};
    int inliers = 0;
    if (const std::optional<PnpRansacResult> solved = SolvePnpRansac(found.world, found.pixels, cameras[f], pnp)) {
      inliers = static_cast<int>(solved->inliers.size());
      const Rigid3d candidate = solved->camera_from_points.Inverse();
      const Rigid3d correction = kinematic[f].Inverse() * candidate * eye_from_hand;
      if (!accuracy || Sigmas(correction, *accuracy) <= options.max_correction_sigmas) {
        pose = candidate;
        double squared = 0;
        for (const int i : solved->inliers) {
          const cv::Point3f& w = found.world[i];
          const Eigen::Vector2d r = cameras[f].Project(solved->camera_from_points * Eigen::Vector3d(w.x, w.y, w.z)) -
                                    Eigen::Vector2d(found.pixels[i].x, found.pixels[i].y);
          squared += r.squaredNorm();
        }
        note << "tracked from " << between << " on " << inliers << " points, RMS "
             << std::sqrt(squared / inliers) << " px";
      }
    }
    if (pose) {
      ++tracked;
    } else {
      pose = guess;
      note << "its kinematic pose corrected as its neighbours' were (" << between << "): "
           << (inliers > 0 ? "the pose of the " + std::to_string(inliers) + " points followed into it is beyond the priors"
                           : std::to_string(found.world.size()) + " points followed into it");
      ++interpolated;
    }
    all.world_from_camera[f] = *pose;
    registration.note = note.str();
    if (accuracy) {
      const Rigid3d correction = kinematic[f].Inverse() * *pose * eye_from_hand;
      registration.correction = FrameRegistration::Correction{RotationDistanceDeg(correction, Rigid3d()),
                                                              correction.translation.norm(), Sigmas(correction, *accuracy)};
    }
  });
  std::ostringstream summary;
  summary.precision(3);
  summary << sub.summary << "; " << keyframes.size() << " keyframes of " << n << " frames, the others followed from them ("
          << tracked << " tracked, " << interpolated << " interpolated";
  if (left_out > 0) summary << ", " << left_out << " left out";
  summary << ") in " << timer.ElapsedSeconds() << " s";
  all.summary = summary.str();
  return all;
}

}  // namespace mvf
