#include "mvf/geometry/rigid3d.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mvf/util/check.h"

namespace mvf {

Rigid3d Rigid3d::FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                    const Eigen::Vector3d& translation) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-15) return Rigid3d(Eigen::Quaterniond::Identity(), translation);
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle)),
                 translation);
}

std::optional<Rigid3d> Rigid3d::FromMatrix(const Eigen::Matrix4d& matrix, double tolerance,
                                           std::string* why) {
  auto fail = [why](const std::string& text) -> std::optional<Rigid3d> {
    if (why) *why = text;
    return std::nullopt;
  };
  if (!matrix.allFinite()) return fail("contains NaN or infinity");
  const Eigen::RowVector4d last_row = matrix.row(3);
  if ((last_row - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tolerance) {
    return fail("last row is not 0 0 0 1");
  }
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  const double orthogonality = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > tolerance) {
    std::ostringstream text;
    text << "rotation is not orthonormal (max |R^T R - I| = " << orthogonality << ")";
    return fail(text.str());
  }
  if (r.determinant() < 0) return fail("rotation has determinant -1 (a reflection)");
  return Rigid3d(Eigen::Quaterniond(r), matrix.topRightCorner<3, 1>());
}

Eigen::Matrix4d Rigid3d::ToMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = RotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inverse = rotation.conjugate();
  return Rigid3d(inverse, -(inverse * translation));
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const Eigen::Matrix3d skew = Skew(phi);
  // J_r = I - (1 - cos t) / t^2 [phi]x + (t - sin t) / t^3 [phi]x^2; its series below 1e-4 rad,
  // where the closed form loses digits.
  double a = 0.5 - theta2 / 24, b = 1.0 / 6 - theta2 / 120;
  if (theta2 > 1e-8) {
    const double theta = std::sqrt(theta2);
    a = (1 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() - a * skew + b * skew * skew;
}

Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double fraction) {
  return Rigid3d(a.rotation.slerp(fraction, b.rotation), a.translation + fraction * (b.translation - a.translation));
}

double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b) {
  return a.rotation.angularDistance(b.rotation) * 180.0 / M_PI;
}

double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b, bool symmetric_about_z) {
  if (!symmetric_about_z) return RotationDistanceDeg(a, b);
  const double cosine = (a.rotation * Eigen::Vector3d::UnitZ()).dot(b.rotation * Eigen::Vector3d::UnitZ());
  return std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
}

Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
               const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = target - eye;
  THROW_CHECK_MSG(z.norm() > 1e-12, << "eye and target coincide");
  const Eigen::Vector3d z_axis = z.normalized();
  const Eigen::Vector3d x = z_axis.cross(up);  // image x points right, y (= z cross x) down
  THROW_CHECK_MSG(x.norm() > 1e-9, << "view direction parallel to up");
  const Eigen::Vector3d x_axis = x.normalized();
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
  Eigen::Matrix3d r;
  r.col(0) = x_axis;
  r.col(1) = y_axis;
  r.col(2) = z_axis;
  return Rigid3d(Eigen::Quaterniond(r), eye);
}

}  // namespace mvf
