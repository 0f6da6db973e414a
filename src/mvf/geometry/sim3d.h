// Similarity transforms: the gauge freedom of a reconstruction from images alone.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mvf/geometry/rigid3d.h"

namespace mvf {

// y = scale * rotation * x + translation.
struct Sim3d {
  double scale = 1;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return scale * (rotation * point) + translation;
  }
  // A camera pose moved into the target frame: its centre is mapped, its orientation rotated.
  Rigid3d operator*(const Rigid3d& world_from_camera) const {
    return Rigid3d(rotation * world_from_camera.rotation, *this * world_from_camera.translation);
  }
};

// The least-squares similarity with target ~ S * source (Umeyama, column k of each matrix a pair).
// nullopt for fewer than 3 points or points (nearly) on a line, where it is not determined.
std::optional<Sim3d> EstimateSimilarity(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target);

}  // namespace mvf
