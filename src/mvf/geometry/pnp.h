// A camera's pose from pixels and the 3D points under them: OpenCV's USAC PnP (P3P samples) and a
// Levenberg-Marquardt refinement on its inliers, with the camera's distortion.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

struct PnpRansacOptions {
  double threshold_px = 4;  // inlier reprojection error, > 0
  int iterations = 1000;    // RANSAC samples, >= 1
  int min_inliers = 6;      // fewer: no pose, >= 4
};

struct PnpRansacResult {
  Rigid3d camera_from_points;  // the points' frame into the camera's
  std::vector<int> inliers;    // indices into the inputs
};

// Pose of `camera` from `pixels` (pixel-centre convention, distorted as imaged) and the `points`
// under them; nullopt when RANSAC finds fewer than `min_inliers`.
std::optional<PnpRansacResult> SolvePnpRansac(const std::vector<cv::Point3f>& points,
                                              const std::vector<cv::Point2f>& pixels, const Camera& camera,
                                              const PnpRansacOptions& options);

}  // namespace mvf
