// Rigid transforms. Frames are named in variables: `world_from_camera * p_in_camera = p_in_world`.
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mvf {

// A rotation followed by a translation: x -> R x + t. The quaternion is kept unit length.
struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation(rotation.normalized()), translation(translation) {}

  // From a rotation vector (axis * angle, radians) and a translation.
  static Rigid3d FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                    const Eigen::Vector3d& translation);

  // From a 4x4 matrix whose top-left block is a rotation within `tolerance` (max abs entry of
  // R^T R - I) with det +1 and whose last row is 0 0 0 1. The rotation is re-orthonormalised.
  // Returns nullopt and says why otherwise.
  static std::optional<Rigid3d> FromMatrix(const Eigen::Matrix4d& matrix, double tolerance,
                                           std::string* why);

  // The rotation as a rotation vector (axis * angle, radians, angle in [0, pi]): the inverse of
  // FromRotationVector.
  Eigen::Vector3d RotationVector() const {
    const Eigen::AngleAxisd angle_axis(rotation);
    return angle_axis.angle() * angle_axis.axis();
  }
  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix4d ToMatrix() const;
  Rigid3d Inverse() const;

  Rigid3d operator*(const Rigid3d& other) const {
    return Rigid3d(rotation * other.rotation, rotation * other.translation + translation);
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
};

inline constexpr double kDegToRad = M_PI / 180;

// The transform `fraction` of the way from `a` to `b`: the rotation slerped, the translation
// interpolated linearly (fraction 0 gives a, 1 gives b).
Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double fraction);

// Angle of the relative rotation between two transforms, in degrees, in [0, 180].
double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b);
// The same for objects symmetric about their z axis when `symmetric_about_z`: the angle between
// the two z axes.
double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b, bool symmetric_about_z);

// [v]x, the matrix of the cross product: Skew(v) * x = v.cross(x).
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);
// SO(3)'s right Jacobian J_r(phi) of a rotation vector: Exp(phi + d) = Exp(phi) Exp(J_r(phi) d) to
// first order in d, so the derivative of Exp(phi) x by phi is -Exp(phi) Skew(x) J_r(phi)
// (docs/references.md).
Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi);

// world_from_camera for a camera at `eye` looking at `target`, with OpenCV axes (x right, y down,
// z forward) and image "up" as close to `up` as possible. Requires eye != target and a view
// direction not parallel to `up`.
Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up);

}  // namespace mvf
