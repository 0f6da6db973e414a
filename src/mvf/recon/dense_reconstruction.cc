#include "mvf/recon/dense_reconstruction.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <limits>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

cv::Mat CameraMatrix(const Camera& camera) {
  return (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
}

// Remapping tables between a distorted camera and its pinhole twin (same K), computed once per
// distinct camera.
struct Undistortion {
  cv::Mat to_pinhole_x, to_pinhole_y;      // for each pinhole pixel, where it lies in the image
  cv::Mat from_pinhole_x, from_pinhole_y;  // for each image pixel, where it lies in the pinhole view
};

Undistortion MakeUndistortion(const Camera& camera) {
  Undistortion u;
  cv::initUndistortRectifyMap(CameraMatrix(camera), cv::Mat(camera.distortion), cv::Mat(), CameraMatrix(camera),
                              cv::Size(camera.width, camera.height), CV_32FC1, u.to_pinhole_x, u.to_pinhole_y);
  u.from_pinhole_x.create(camera.height, camera.width, CV_32F);
  u.from_pinhole_y.create(camera.height, camera.width, CV_32F);
  tbb::parallel_for(0, camera.height, [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d n = camera.PixelToNormalized(Eigen::Vector2d(x, y));
      u.from_pinhole_x.at<float>(y, x) = static_cast<float>(camera.fx * n.x() + camera.cx);
      u.from_pinhole_y.at<float>(y, x) = static_cast<float>(camera.fy * n.y() + camera.cy);
    }
  });
  return u;
}

// How many times the stereo's images are halved (DenseOptions::min_pixels_per_voxel): the
// reference views' pixel footprint at the median depth of the sparse points they see (over all
// of them), against the fusion's voxel, while the coarsest pyramid level keeps 16 pixels a side.
int ImageHalvings(const std::vector<int>& reference_frames, const std::vector<Camera>& cameras,
                  const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse, int levels,
                  const DenseOptions& options) {
  if (options.min_pixels_per_voxel <= 0 || options.fusion.voxel_size_m <= 0) return 0;
  std::vector<int> reference_of(cameras.size(), -1);
  int smallest_side = std::numeric_limits<int>::max();
  for (std::size_t r = 0; r < reference_frames.size(); ++r) {
    reference_of[reference_frames[r]] = static_cast<int>(r);
    smallest_side = std::min({smallest_side, cameras[reference_frames[r]].width, cameras[reference_frames[r]].height});
  }
  std::vector<Rigid3d> camera_from_world;
  for (const Rigid3d& pose : world_from_camera) camera_from_world.push_back(pose.Inverse());
  std::vector<double> footprints;
  for (std::size_t k = 0; k < sparse.points.size(); ++k) {
    for (const int frame : sparse.frames[k]) {
      if (reference_of[frame] < 0) continue;
      const double z = (camera_from_world[frame] * sparse.points[k].cast<double>()).z();
      if (z > 0) footprints.push_back(z / cameras[frame].fx);
    }
  }
  if (footprints.empty()) return 0;
  std::nth_element(footprints.begin(), footprints.begin() + footprints.size() / 2, footprints.end());
  const double pixels_per_voxel = options.fusion.voxel_size_m / footprints[footprints.size() / 2];
  int halvings = 0;
  while (pixels_per_voxel / (2 << halvings) >= options.min_pixels_per_voxel &&
         (smallest_side >> (halvings + levels)) >= 16) {
    ++halvings;
  }
  return halvings;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(DenseOptions, keyframes, sources, stereo, geometric_consistency, geometric_neighbours, fusion, fusion_neighbours, min_pixels_per_voxel, mesh, table)

bool DenseOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("keyframes", keyframes)
      .Part("sources", sources)
      .Part("stereo", stereo)
      .AtLeast("geometric_neighbours", geometric_neighbours, 1)
      .Part("fusion", fusion)
      .AtLeast("fusion_neighbours", fusion_neighbours, 1)
      .AtLeast("min_pixels_per_voxel", min_pixels_per_voxel, 0)
      .Part("mesh", mesh)
      .Part("table", table);
}

std::string DenseResult::BriefReport() const {
  std::ostringstream text;
  text << depth_maps.size() << " depth maps";
  if (image_halvings > 0) text << " (images halved " << image_halvings << (image_halvings == 1 ? " time)" : " times)");
  text << ", " << num_consistent_pixels << " consistent pixels, "
       << cloud.size() << " points, " << mesh.mesh.triangles.size() << " mesh triangles";
  if (!mesh.mesh.triangles.empty()) text << " (" << FormatFixed(1000 * mesh.voxel_size_m, 1) << " mm voxels)";
  text << "; stereo " << stereo_s
       << " s, fusion " << fusion_s << " s, mesh " << mesh_s << " s";
  return text.str();
}

DenseResult ReconstructDense(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                             const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse,
                             const std::vector<std::pair<double, double>>& depth_ranges, const DenseOptions& options,
                             const ProgressCallback& progress, const CameraMasks& masks,
                             const std::optional<Eigen::Vector3d>& gravity) {
  THROW_CHECK_OPTIONS(options);
  const std::size_t n = images.size();
  THROW_CHECK(cameras.size() == n && world_from_camera.size() == n && depth_ranges.size() == n);
  THROW_CHECK(masks.Empty() || std::all_of(cameras.begin(), cameras.end(), [&](const Camera& c) {
                return c.width == masks.capture.cols && c.height == masks.capture.rows;
              }));
  Timer timer;

  // Reference views: keyframes among the frames with a depth range (the others have no sparse
  // points: left out, or between a scan's keyframes) that have at least one source view.
  std::vector<int> usable, keyframes;
  std::vector<Rigid3d> usable_poses;
  for (std::size_t i = 0; i < n; ++i) {
    if (depth_ranges[i].second <= 0) continue;
    usable.push_back(static_cast<int>(i));
    usable_poses.push_back(world_from_camera[i]);
  }
  for (const int k : SelectKeyframes(usable_poses, options.keyframes)) keyframes.push_back(usable[k]);
  std::vector<int> all_frames(n);
  for (std::size_t i = 0; i < n; ++i) all_frames[i] = static_cast<int>(i);
  DenseResult result;
  std::vector<int> reference_frames;  // the frames that get a depth map
  std::vector<std::vector<int>> sources;
  for (int k : keyframes) {
    std::vector<int> s = SelectSourceViews(k, all_frames, world_from_camera, sparse, options.sources);
    if (s.empty()) continue;
    reference_frames.push_back(k);
    sources.push_back(std::move(s));
  }
  if (reference_frames.empty()) {
    throw std::runtime_error("dense reconstruction: no keyframe shares sparse points with another frame");
  }

  // Undistorted images and pyramids of every frame the stereo reads.
  std::vector<char> needed(n, 0);
  for (std::size_t r = 0; r < reference_frames.size(); ++r) {
    needed[reference_frames[r]] = 1;
    for (int s : sources[r]) needed[s] = 1;
  }
  std::map<std::size_t, Undistortion> undistortions;  // by the index of the first frame with that camera
  std::vector<const Undistortion*> undistortion_of(n, nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    if (!needed[i] || !cameras[i].HasDistortion()) continue;
    for (const auto& [first, u] : undistortions) {
      if (cameras[first] == cameras[i]) undistortion_of[i] = &u;
    }
    if (!undistortion_of[i]) undistortion_of[i] = &(undistortions[i] = MakeUndistortion(cameras[i]));
  }
  const std::unique_ptr<DepthEstimator> estimator = options.stereo.Make();
  const int levels = estimator->NumLevels();
  result.image_halvings = ImageHalvings(reference_frames, cameras, world_from_camera, sparse, levels, options);
  // Undistorted and halved images, with their pinhole cameras.
  std::vector<cv::Mat> undistorted(n);
  std::vector<Camera> pinholes(n);
  std::vector<StereoView> views(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    if (!needed[i]) return;
    if (undistortion_of[i]) {
      cv::remap(images[i], undistorted[i], undistortion_of[i]->to_pinhole_x, undistortion_of[i]->to_pinhole_y,
                cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    } else {
      undistorted[i] = images[i];
    }
    pinholes[i] = cameras[i].WithoutDistortion();
    for (int h = 0; h < result.image_halvings; ++h) {
      cv::Mat half;
      cv::resize(undistorted[i], half, cv::Size((undistorted[i].cols + 1) / 2, (undistorted[i].rows + 1) / 2), 0, 0,
                 cv::INTER_AREA);
      undistorted[i] = half;
      pinholes[i] = pinholes[i].Resized(half.cols, half.rows);
    }
    views[i] = MakeStereoView(undistorted[i], pinholes[i], world_from_camera[i], levels);
  });

  // The table in the sparse points (of the frames that see them).
  {
    PointCloud sparse_cloud;
    sparse_cloud.points = sparse.points;
    std::vector<Rigid3d> seeing;
    for (std::size_t i = 0; i < n; ++i) {
      if (depth_ranges[i].second > 0) seeing.push_back(world_from_camera[i]);
    }
    if (const std::optional<TablePlane> table = EstimateTablePlane(sparse_cloud, seeing, options.table, gravity)) {
      result.table_plane = table->plane;
    }
  }

  // Depth maps, views in parallel.
  const std::size_t num_references = reference_frames.size();
  std::vector<DepthMap> depth(num_references);
  std::atomic<int> done{0};
  tbb::parallel_for(std::size_t{0}, num_references, [&](std::size_t r) {
    const int frame = reference_frames[r];
    std::vector<const StereoView*> source_views;
    for (int s : sources[r]) source_views.push_back(&views[s]);
    depth[r] = estimator->Estimate(views[frame], source_views, depth_ranges[frame].first, depth_ranges[frame].second,
                                   result.table_plane);
    if (!masks.Empty()) {
      // The frame's mask on the depth map's (pinhole) grid: what is not the scene gets no depth.
      cv::Mat mask = masks.Frame(frame);
      if (undistortion_of[frame]) {
        cv::Mat pinhole;  // remap does not write over its input
        cv::remap(mask, pinhole, undistortion_of[frame]->to_pinhole_x, undistortion_of[frame]->to_pinhole_y,
                  cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(255));
        mask = pinhole;
      }
      if (mask.size() != depth[r].depth.size()) {
        cv::Mat halved;  // a pixel of the halved grid is masked where its nearest full-size one is
        cv::resize(mask, halved, depth[r].depth.size(), 0, 0, cv::INTER_NEAREST);
        mask = halved;
      }
      depth[r].depth.setTo(0, mask == 0);
      if (!depth[r].cost.empty()) depth[r].cost.setTo(2, mask == 0);
    }
    const int finished = ++done;
    if (progress) progress("stereo", finished, static_cast<int>(num_references));
  });

  // Each depth map's best-scoring fellow reference views: the geometric pass's neighbours (the
  // first geometric_neighbours) and the fusion's.
  SourceViewOptions neighbour_options = options.sources;
  neighbour_options.max_source_views = std::max(options.fusion_neighbours, options.geometric_neighbours);
  std::vector<int> index_of(n, -1);
  for (std::size_t q = 0; q < num_references; ++q) index_of[reference_frames[q]] = static_cast<int>(q);
  std::vector<std::vector<int>> neighbours(num_references);
  for (std::size_t r = 0; r < num_references; ++r) {
    for (int neighbour : SelectSourceViews(reference_frames[r], reference_frames, world_from_camera,
                                           sparse, neighbour_options)) {
      neighbours[r].push_back(index_of[neighbour]);
    }
  }
  if (options.geometric_consistency) {
    std::vector<DepthMap> refined(num_references);
    done = 0;
    tbb::parallel_for(std::size_t{0}, num_references, [&](std::size_t r) {
      const int frame = reference_frames[r];
      std::vector<const StereoView*> source_views;
      for (int s : sources[r]) source_views.push_back(&views[s]);
      std::vector<DepthNeighbour> geometric;
      for (std::size_t j = 0; j < neighbours[r].size() && static_cast<int>(j) < options.geometric_neighbours; ++j) {
        const int q = neighbours[r][j];
        geometric.push_back({&views[reference_frames[q]], &depth[q].depth});
      }
      refined[r] = estimator->RefineGeometric(views[frame], source_views, depth[r].depth, geometric,
                                              depth_ranges[frame].first, depth_ranges[frame].second,
                                              result.table_plane);
      const int finished = ++done;
      if (progress) progress("geometric consistency", finished, static_cast<int>(num_references));
    });
    depth = std::move(refined);
  }
  result.stereo_s = timer.ElapsedSeconds();
  timer.Restart();

  // Fusion: each depth map against its best-scoring fellow reference views.
  std::vector<FusionView> fusion_views(num_references);
  for (std::size_t r = 0; r < num_references; ++r) {
    const int frame = reference_frames[r];
    FusionView& view = fusion_views[r];
    view.depth = depth[r].depth;
    if (options.fusion.weight_by_cost) view.cost = depth[r].cost;  // else freed with `depth` below
    view.color = undistorted[frame];
    view.camera = pinholes[frame];
    view.world_from_camera = world_from_camera[frame];
    for (std::size_t j = 0; j < neighbours[r].size() && static_cast<int>(j) < options.fusion_neighbours; ++j) {
      view.neighbours.push_back(neighbours[r][j]);
    }
  }
  depth.clear();
  FusionResult fused = FuseDepthMaps(fusion_views, options.fusion);
  result.cloud = std::move(fused.cloud);
  result.num_consistent_pixels = fused.num_consistent_pixels;
  // Depth maps back onto each frame's own (distorted, full-size) pixel grid: per pixel of the
  // frame, where it lies on the stereo's grid, through the undistortion and scaled as
  // Camera::Resized scales (centres at integers); the maps once per distinct camera.
  std::vector<std::pair<Camera, std::array<cv::Mat, 2>>> to_stereo_grid;
  auto stereo_grid_maps = [&](int frame) -> const std::array<cv::Mat, 2>& {
    for (const auto& [camera, maps] : to_stereo_grid) {
      if (camera == cameras[frame]) return maps;
    }
    std::array<cv::Mat, 2> maps;
    if (const Undistortion* u = undistortion_of[frame]) {
      maps = {u->from_pinhole_x, u->from_pinhole_y};
    } else {
      maps = {cv::Mat(cameras[frame].height, cameras[frame].width, CV_32F),
              cv::Mat(cameras[frame].height, cameras[frame].width, CV_32F)};
      for (int y = 0; y < maps[0].rows; ++y) {
        for (int x = 0; x < maps[0].cols; ++x) {
          maps[0].at<float>(y, x) = static_cast<float>(x);
          maps[1].at<float>(y, x) = static_cast<float>(y);
        }
      }
    }
    if (result.image_halvings > 0) {  // into new maps: the undistortion's stay as they are
      const double sx = static_cast<double>(pinholes[frame].width) / cameras[frame].width;
      const double sy = static_cast<double>(pinholes[frame].height) / cameras[frame].height;
      std::array<cv::Mat, 2> scaled;
      maps[0].convertTo(scaled[0], CV_32F, sx, 0.5 * sx - 0.5);
      maps[1].convertTo(scaled[1], CV_32F, sy, 0.5 * sy - 0.5);
      maps = scaled;
    }
    return to_stereo_grid.emplace_back(cameras[frame], maps).second;
  };
  result.depth_maps.resize(num_references);
  for (std::size_t r = 0; r < num_references; ++r) {
    const int frame = reference_frames[r];
    result.depth_maps[r].frame = frame;
    if (!undistortion_of[frame] && result.image_halvings == 0) {
      result.depth_maps[r].depth = fused.fused_depth[r];  // shares the pixels (the mesh reads them too)
      continue;
    }
    const std::array<cv::Mat, 2>& maps = stereo_grid_maps(frame);
    cv::remap(fused.fused_depth[r], result.depth_maps[r].depth, maps[0], maps[1], cv::INTER_NEAREST,
              cv::BORDER_CONSTANT);
  }
  result.fusion_s = timer.ElapsedSeconds();
  if (progress) progress("fusion", 1, 1);
  if (options.mesh.enabled) {
    timer.Restart();
    for (std::size_t r = 0; r < num_references; ++r) fusion_views[r].depth = fused.fused_depth[r];
    result.mesh = MeshFromDepthMaps(fusion_views, options.mesh);
    result.mesh_s = timer.ElapsedSeconds();
    if (progress) progress("mesh", 1, 1);
  }
  return result;
}

}  // namespace mvf
