#include "mvf/geometry/sim3d.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "mvf/util/check.h"

namespace mvf {

std::optional<Sim3d> EstimateSimilarity(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target) {
  THROW_CHECK(source.cols() == target.cols());
  if (source.cols() < 3) return std::nullopt;
  const Eigen::Matrix3Xd centred = source.colwise() - source.rowwise().mean();
  const Eigen::Vector3d spread = Eigen::JacobiSVD<Eigen::Matrix3Xd>(centred).singularValues();
  if (!(spread[1] > 1e-6 * std::max(1.0, spread[0]))) return std::nullopt;
  const Eigen::Matrix4d similarity = Eigen::umeyama(source, target, /*with_scaling=*/true);
  const Eigen::Matrix3d scaled_rotation = similarity.topLeftCorner<3, 3>();
  Sim3d result;
  result.scale = std::cbrt(scaled_rotation.determinant());
  result.rotation = Eigen::Quaterniond(scaled_rotation / result.scale).normalized();
  result.translation = similarity.topRightCorner<3, 1>();
  return result;
}

}  // namespace mvf
