#include "mvf/geometry/pnp.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "mvf/util/check.h"

namespace mvf {

std::optional<PnpRansacResult> SolvePnpRansac(const std::vector<cv::Point3f>& points,
                                              const std::vector<cv::Point2f>& pixels, const Camera& camera,
                                              const PnpRansacOptions& options) {
  THROW_CHECK(points.size() == pixels.size());
  THROW_CHECK(options.threshold_px > 0 && options.iterations >= 1 && options.min_inliers >= 4);
  if (static_cast<int>(points.size()) < options.min_inliers) return std::nullopt;
  cv::Mat K, rvec, tvec;
  cv::eigen2cv(camera.K(), K);
  const cv::Mat distortion(1, 5, CV_64F, const_cast<double*>(camera.distortion.data()));
  PnpRansacResult result;
  if (!cv::solvePnPRansac(points, pixels, K, distortion, rvec, tvec, false, options.iterations,
                          static_cast<float>(options.threshold_px), 0.999, result.inliers, cv::SOLVEPNP_AP3P) ||
      static_cast<int>(result.inliers.size()) < options.min_inliers) {
    return std::nullopt;
  }
  std::vector<cv::Point3f> inlier_points;
  std::vector<cv::Point2f> inlier_pixels;
  for (const int i : result.inliers) {
    inlier_points.push_back(points[i]);
    inlier_pixels.push_back(pixels[i]);
  }
  cv::solvePnPRefineLM(inlier_points, inlier_pixels, K, distortion, rvec, tvec);
  Eigen::Vector3d rotation_vector, translation;
  cv::cv2eigen(rvec, rotation_vector);
  cv::cv2eigen(tvec, translation);
  result.camera_from_points = Rigid3d::FromRotationVector(rotation_vector, translation);
  return result;
}

}  // namespace mvf
