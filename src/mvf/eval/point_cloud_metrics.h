// Point cloud accuracy against a ground-truth surface (Tanks and Temples rules).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

struct FScore {
  double threshold_m = 0;
  double precision = 0;  // share of reconstructed points within the threshold of the truth; higher is better
  double recall = 0;     // share of true points within the threshold of the reconstruction; higher is better
  double fscore = 0;     // 2 P R / (P + R); higher is better
  std::size_t reconstructed_points = 0, true_points = 0;  // after cropping and downsampling
};

// The bounding box of `cloud` grown by `margin` on every side (the Tanks-and-Temples crop).
Eigen::AlignedBox3d BoundsWithMargin(const PointCloud& cloud, double margin);

// For each threshold tau: both clouds voxel-downsampled at tau / 2 (Open3D), the reconstruction
// cropped to `crop` when given (the truth's bounds plus a margin), then precision, recall and F.
// An empty cloud gives zeros.
std::vector<FScore> ComputeFScores(const PointCloud& reconstruction, const PointCloud& truth,
                                   const std::vector<double>& thresholds_m,
                                   const std::optional<Eigen::AlignedBox3d>& crop = std::nullopt);

// The points of `surface` that at least `min_views` of the views see (DTU's observation masks): a
// point is seen by a view when it projects into the image in front of the camera and the view's
// true depth (`true_depth_m`, CV_32F z-depth in metres, 0 = none, one per camera) at one of the
// four pixels around its projection lies within `tolerance_m` plus 1% of its depth. Recall
// against this part is what a method could reach from these views.
PointCloud SurfaceSeenByViews(const PointCloud& surface, const std::vector<Camera>& cameras,
                              const std::vector<Rigid3d>& world_from_camera, const std::vector<cv::Mat>& true_depth_m,
                              int min_views, double tolerance_m = 0.003);

}  // namespace mvf
