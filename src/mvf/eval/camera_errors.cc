#include "mvf/eval/camera_errors.h"

#include <algorithm>
#include <cmath>
#include <numeric>


#include "mvf/util/check.h"

namespace mvf {

ErrorStats ComputeErrorStats(std::vector<double> values) {
  ErrorStats stats;
  if (values.empty()) return stats;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  stats.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  stats.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  // Nearest-rank 90th percentile.
  stats.p90 = values[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.9 * n)) - 1)];
  stats.max = values.back();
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
  errors.alignment = EstimateSimilarity(source, target);
  if (!errors.alignment) {
    errors.aligned_rotation_deg = errors.rotation_deg;
    errors.aligned_translation_m = errors.translation_m;
    return errors;
  }
  for (int i = 0; i < n; ++i) {
    const Rigid3d aligned = *errors.alignment * estimated[i];
    errors.aligned_rotation_deg.push_back(RotationDistanceDeg(aligned, truth[i]));
    errors.aligned_translation_m.push_back((aligned.translation - truth[i].translation).norm());
  }
  return errors;
}

NoiseSpread KinematicNoiseSpread(const std::vector<Rigid3d>& true_world_from_camera,
                                 const std::vector<Rigid3d>& kinematic_world_from_camera,
                                 const Rigid3d& true_camera_from_kinematic_camera) {
  THROW_CHECK(true_world_from_camera.size() == kinematic_world_from_camera.size() && !true_world_from_camera.empty());
  double rotation = 0, translation = 0;
  for (std::size_t i = 0; i < true_world_from_camera.size(); ++i) {
    const Rigid3d noise =
        (true_world_from_camera[i] * true_camera_from_kinematic_camera).Inverse() * kinematic_world_from_camera[i];
    rotation += (noise.RotationVector() * 180 / M_PI).squaredNorm();
    translation += noise.translation.squaredNorm();
  }
  const double count = 3.0 * true_world_from_camera.size();
  return {std::sqrt(rotation / count), std::sqrt(translation / count)};
}

}  // namespace mvf
