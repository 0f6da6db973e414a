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
  // OpenCV's USAC (P3P samples, MSAC scores, local optimisation) rather than its classic loop of
  // AP3P samples: the known-object detector's searches that find no object (most of its RANSACs,
  // 100-200 chance matches with up to 8 agreeing) take 3 ms each instead of 13, and the same
  // instances are found (objects/textured_model_detector.cc; the 60-frame e2e capture's detection
  // 1.59 -> 0.91 s; the object benchmark's single-view AUC 0.437 -> 0.465).
  cv::UsacParams usac;
  usac.threshold = options.threshold_px;
  usac.confidence = 0.999;
  usac.maxIterations = options.iterations;
  if (!cv::solvePnPRansac(points, pixels, K, distortion, rvec, tvec, result.inliers, usac) ||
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
