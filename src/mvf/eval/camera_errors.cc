#include "mvf/eval/camera_errors.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "mvf/util/check.h"

namespace mvf {

ErrorStats ComputeErrorStats(std::vector<double> values) {
  ErrorStats stats;
  if (values.empty()) return stats;
  stats.mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  stats.max = *std::max_element(values.begin(), values.end());
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  stats.median = values[middle];
  if (values.size() % 2 == 0) {
    stats.median = 0.5 * (stats.median + *std::max_element(values.begin(), values.begin() + middle));
  }
  // Nearest-rank 90th percentile.
  std::sort(values.begin(), values.end());
  stats.p90 = values[std::min(values.size() - 1, static_cast<std::size_t>(std::ceil(0.9 * values.size())) - 1)];
  return stats;
}

CameraErrors EvaluateCameraPoses(const std::vector<Rigid3d>& estimated,
                                 const std::vector<Rigid3d>& truth) {
  THROW_CHECK(!estimated.empty() && estimated.size() == truth.size());
  const int n = static_cast<int>(estimated.size());
  CameraErrors errors;
  for (int i = 0; i < n; ++i) {
    errors.rotation_deg.push_back(RotationDistanceDeg(estimated[i], truth[i]));
    errors.translation_m.push_back((estimated[i].translation - truth[i].translation).norm());
  }
  Eigen::Matrix3Xd source(3, n), target(3, n);
  for (int i = 0; i < n; ++i) {
    source.col(i) = estimated[i].translation;
    target.col(i) = truth[i].translation;
  }
  // Umeyama needs a spread that is not degenerate (not all centres on a line).
  const Eigen::Matrix3Xd centred = source.colwise() - source.rowwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  if (n >= 3 && spread[1] > 1e-6 * std::max(1.0, spread[0])) {
    const Eigen::Matrix4d similarity = Eigen::umeyama(source, target, /*with_scaling=*/true);
    Sim3d alignment;
    const Eigen::Matrix3d scaled_rotation = similarity.topLeftCorner<3, 3>();
    alignment.scale = std::cbrt(scaled_rotation.determinant());
    alignment.rotation = Eigen::Quaterniond(scaled_rotation / alignment.scale).normalized();
    alignment.translation = similarity.topRightCorner<3, 1>();
    errors.alignment = alignment;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d centre =
          alignment.scale * (alignment.rotation * estimated[i].translation) + alignment.translation;
      errors.aligned_translation_m.push_back((centre - truth[i].translation).norm());
      errors.aligned_rotation_deg.push_back(
          (alignment.rotation * estimated[i].rotation).angularDistance(truth[i].rotation) * 180 / M_PI);
    }
  } else {
    errors.aligned_rotation_deg = errors.rotation_deg;
    errors.aligned_translation_m = errors.translation_m;
  }
  return errors;
}

}  // namespace mvf
