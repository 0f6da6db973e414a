// Point cloud accuracy against a ground-truth surface (Tanks and Temples rules).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "mvf/geometry/point_cloud.h"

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

}  // namespace mvf
