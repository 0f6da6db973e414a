#include "mvf/geometry/camera.h"

#include <cmath>

#include <Eigen/LU>

#include "mvf/util/check.h"

namespace mvf {

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& p_in_camera) const {
  return NormalizedToPixel(p_in_camera.head<2>() / p_in_camera.z());
}

Eigen::Vector2d Camera::NormalizedToPixel(const Eigen::Vector2d& normalized, Eigen::Matrix2d* jacobian) const {
  double x = normalized.x(), y = normalized.y();
  Eigen::Matrix2d distortion_jacobian = Eigen::Matrix2d::Identity();
  if (HasDistortion()) {
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (jacobian) {
      const double radial_by_r2 = k1 + r2 * (2 * k2 + 3 * r2 * k3);
      const double cross = 2 * x * y * radial_by_r2 + 2 * p1 * x + 2 * p2 * y;
      distortion_jacobian << radial + 2 * x * x * radial_by_r2 + 2 * p1 * y + 6 * p2 * x, cross,
          cross, radial + 2 * y * y * radial_by_r2 + 6 * p1 * y + 2 * p2 * x;
    }
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    x = xd;
    y = yd;
  }
  if (jacobian) *jacobian = Eigen::Vector2d(fx, fy).asDiagonal() * distortion_jacobian;
  return Eigen::Vector2d(fx * x + cx, fy * y + cy);
}

Eigen::Vector2d Camera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (!HasDistortion()) return distorted;
  // Newton iterations on distort(n) - distorted, from the distorted point; a few steps for lens
  // distortion of realistic size.
  const Eigen::Vector2d inverse_focal(1 / fx, 1 / fy);
  Eigen::Vector2d n = distorted;
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::Matrix2d jacobian;
    const Eigen::Vector2d residual = (NormalizedToPixel(n, &jacobian) - Eigen::Vector2d(cx, cy)).cwiseProduct(inverse_focal) - distorted;
    if (residual.squaredNorm() < 1e-24) break;
    n -= (inverse_focal.asDiagonal() * jacobian).inverse() * residual;
  }
  return n;
}

bool Camera::Check(std::string* why) const {
  auto fail = [why](const char* text) {
    if (why) *why = text;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("width and height must be positive");
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx <= 0 || fy <= 0) {
    return fail("fx and fy must be positive and finite");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) return fail("cx and cy must be finite");
  for (double d : distortion) {
    if (!std::isfinite(d)) return fail("distortion must be finite");
  }
  return true;
}

bool operator==(const Camera& a, const Camera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

}  // namespace mvf
