// Geometric-consistency fusion of depth maps into one coloured cloud with normals, then voxel
// averaging (in parallel, depth_fusion.cc says why not Open3D's) and Open3D's statistical outlier
// removal.
//
// A pixel of a reference depth map survives when at least `min_consistent_views` of its
// neighbour depth maps agree: its point, projected into the neighbour, read back at that pixel's
// depth and projected into the reference again, lands within max_reprojection_px of the pixel
// with a depth within max_relative_depth (CasMVSNet's check), and at most
// `max_free_space_violations` neighbours see past it: their depth at its projection lies beyond it
// by more than free_space_margin (relative), so the point would sit in space they saw empty (the
// free-space test of Merrell et al.'s visibility-based fusion; it removes the foreground that
// bleeds over the background at silhouettes, which neighbours with similar baselines confirm).
// Off by default: it raises the cloud's precision, but it also removes the points between
// touching objects that Level 2 separates them by (docs/decisions/2026-12-22-free-space-test-off-by-default.md).
// Its fused point is the mean of its own and the agreeing points; with weight_by_cost each is
// weighted by its depth's matching confidence, 1 / (cost + cost_weight_offset) with the stereo's
// 1 - NCC as the cost (OpenMVS's confidence-weighted fusion: the better-matched depths count
// more; off by default: a more precise cloud at 2 mm, nothing at 5 mm, and Level 2 no better,
// docs/decisions/2026-12-23-cost-weighted-fusion-off-by-default.md). Its colour is that of the reference pixel; its normal from the depth
// map's local gradient, facing the camera.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"

namespace mvf {

struct FusionView {
  cv::Mat depth;   // CV_32F z-depth, metres, 0 = none; the size of `camera`
  cv::Mat color;   // CV_8UC3 BGR, the same size (the undistorted image)
  cv::Mat cost;    // CV_32F matching cost of each depth (1 - NCC), the same size; empty: all equal
  Camera camera;   // pinhole (no distortion)
  Rigid3d world_from_camera;
  std::vector<int> neighbours;  // indexes of the views its pixels are checked against
};

struct FusionOptions {
  double max_reprojection_px = 1.0;  // > 0
  double max_relative_depth = 0.01;  // > 0
  int min_consistent_views = 1;      // >= 0 (0 keeps every estimated pixel: no check at all)
  // -1 = no free-space test (off by default: Level 2 separates touching objects by the gaps it
  // removes; docs/decisions/2026-12-22-free-space-test-off-by-default.md), >= -1
  int max_free_space_violations = -1;
  double free_space_margin = 0.03;    // > 0
  // The confidence-weighted mean (views without costs: equal); off: a gain at 2 mm only
  // (docs/decisions/2026-12-23-cost-weighted-fusion-off-by-default.md).
  bool weight_by_cost = false;
  double cost_weight_offset = 0.01;   // > 0; smaller trusts the best-matched depth more
  double voxel_size_m = 0.002;       // downsampling voxel, 0 = none
  int outlier_neighbours = 20;       // statistical outlier removal, 0 = none
  double outlier_std_ratio = 2.0;    // > 0
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(FusionOptions);

struct FusionResult {
  PointCloud cloud;                  // world frame, with colours (RGB [0, 1]) and unit normals
  std::vector<cv::Mat> fused_depth;  // per view, the fused z-depth of its surviving pixels (0 elsewhere)
  std::size_t num_consistent_pixels = 0;  // before downsampling and outlier removal
};

// Views are processed in parallel.
FusionResult FuseDepthMaps(const std::vector<FusionView>& views, const FusionOptions& options);

}  // namespace mvf
