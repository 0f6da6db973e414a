#include "mvf/objects/cuboid_pnp.h"

#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace mvf {

std::optional<Rigid3d> EstimateCuboidPose(const CuboidDetection& detection, const Camera& camera,
                                          const std::array<Eigen::Vector3d, kNumCuboidKeypoints>& keypoints_in_object,
                                          unsigned subset) {
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;  // normalised (undistorted) coordinates
  for (int k = 0; k < kNumCuboidKeypoints; ++k) {
    if (!detection.Has(k) || !(subset & (1u << k))) continue;
    const Eigen::Vector3d& p = keypoints_in_object[k];
    const Eigen::Vector2d n = camera.PixelToNormalized(detection.keypoints_px[k]);
    object_points.emplace_back(p.x(), p.y(), p.z());
    image_points.emplace_back(n.x(), n.y());
  }
  if (object_points.size() < 4) return std::nullopt;
  const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat rvec, tvec;
  try {
    if (object_points.size() < 6 &&
        !cv::solvePnP(object_points, image_points, identity, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP)) {
      return std::nullopt;
    }
    if (!cv::solvePnP(object_points, image_points, identity, cv::noArray(), rvec, tvec, !rvec.empty(),
                      cv::SOLVEPNP_ITERATIVE)) {
      return std::nullopt;
    }
  } catch (const cv::Exception&) {
    return std::nullopt;  // degenerate configurations (e.g. collinear points) throw in OpenCV
  }
  Eigen::Vector3d rotation_vector, translation;
  cv::cv2eigen(rvec, rotation_vector);
  cv::cv2eigen(tvec, translation);
  if (!rotation_vector.allFinite() || !translation.allFinite()) return std::nullopt;
  const Rigid3d camera_from_object = Rigid3d::FromRotationVector(rotation_vector, translation);
  if ((camera_from_object * keypoints_in_object[8]).z() <= 0) return std::nullopt;
  return camera_from_object;
}

}  // namespace mvf
