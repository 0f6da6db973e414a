// Pinhole camera with the OpenCV distortion model (k1, k2, p1, p2, k3).
//
// Conventions, once for the whole project: camera axes x right, y down, z forward (OpenCV);
// pixel (0, 0) is the CENTRE of the top-left pixel, so pixel (u, v) covers [u-0.5, u+0.5) x
// [v-0.5, v+0.5). COLMAP puts that centre at (0.5, 0.5); io/colmap_text converts.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace mvf {

struct Camera {
  int width = 0;   // pixels
  int height = 0;  // pixels
  double fx = 0, fy = 0;  // focal lengths, pixels
  double cx = 0, cy = 0;  // principal point, pixels (pixel-centre convention above)
  std::array<double, 5> distortion{};  // OpenCV k1, k2, p1, p2, k3; all zero = none

  // Square pixels, no distortion, the principal point at the image centre.
  static Camera Pinhole(int width, int height, double focal_px) {
    Camera camera;
    camera.width = width;
    camera.height = height;
    camera.fx = camera.fy = focal_px;
    camera.cx = 0.5 * (width - 1);
    camera.cy = 0.5 * (height - 1);
    return camera;
  }

  bool HasDistortion() const;
  Eigen::Matrix3d K() const;
  // The same K without distortion: the camera of its images once undistorted.
  Camera WithoutDistortion() const {
    Camera pinhole = *this;
    pinhole.distortion = {};
    return pinhole;
  }

  // The camera of its images resized to width x height (pixel centres at integers); distortion
  // is kept (it acts on normalised coordinates).
  Camera Resized(int new_width, int new_height) const {
    Camera resized = *this;
    const double sx = static_cast<double>(new_width) / width, sy = static_cast<double>(new_height) / height;
    resized.width = new_width;
    resized.height = new_height;
    resized.fx *= sx;
    resized.fy *= sy;
    resized.cx = (cx + 0.5) * sx - 0.5;
    resized.cy = (cy + 0.5) * sy - 0.5;
    return resized;
  }

  // Pixel of a point given in the camera frame. Requires z > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_in_camera) const;
  // Applies the distortion to normalised coordinates (x/z, y/z) and then K.
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& normalized) const { return NormalizedToPixel(normalized, nullptr); }
  // The same, with its derivative by the normalised coordinates in `jacobian` when not null.
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& normalized, Eigen::Matrix2d* jacobian) const;
  // Inverse of NormalizedToPixel (iterative undistortion, accurate to 1e-10 for the moderate
  // distortion of real lenses).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;
  // The ray (x, y, 1) in the camera frame through `pixel`: multiply by a z-depth for the point.
  Eigen::Vector3d PixelToRay(const Eigen::Vector2d& pixel) const {
    const Eigen::Vector2d n = PixelToNormalized(pixel);
    return Eigen::Vector3d(n.x(), n.y(), 1.0);
  }
  bool InImage(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 &&
           pixel.y() < height - 0.5;
  }

  // False (with the reason) for non-positive sizes or focal lengths, non-finite values.
  bool Check(std::string* why) const;
};

bool operator==(const Camera& a, const Camera& b);

}  // namespace mvf
