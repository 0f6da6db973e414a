// The pose of one cuboid detection in its camera (DOPE's PnP step).
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

// Bit k set = keypoint k takes part.
inline constexpr unsigned kAllCuboidKeypoints = (1u << kNumCuboidKeypoints) - 1;

// camera_from_object from the present keypoints of `detection` that `subset` selects, at least 4
// (else nullopt). Keypoints are undistorted first. Six or more points: OpenCV's iterative PnP as in
// DOPE; 4-5 points: SQPnP (globally optimal, where DOPE uses P3P), then the iterative refinement.
// A solution with the object behind the camera is nullopt, as is a failed solve.
std::optional<Rigid3d> EstimateCuboidPose(const CuboidDetection& detection, const Camera& camera,
                                          const std::array<Eigen::Vector3d, kNumCuboidKeypoints>& keypoints_in_object,
                                          unsigned subset = kAllCuboidKeypoints);

}  // namespace mvf
