// Camera pose errors against ground truth.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/rigid3d.h"
#include "mvf/geometry/sim3d.h"

namespace mvf {

// Mean, median, 90th percentile and maximum of a list of errors.
struct ErrorStats {
  double mean = 0, median = 0, p90 = 0, max = 0;
};
ErrorStats ComputeErrorStats(std::vector<double> values);

struct CameraErrors {
  // Per frame, in the world frame as given: rotation angle (deg) and camera-centre distance (m).
  // Lower is better. They measure the reconstruction and how well the world frame was kept.
  std::vector<double> rotation_deg, translation_m;
  // Per frame, after the least-squares similarity that maps the estimated camera centres onto
  // the true ones (Umeyama): the reconstruction's own shape error. Needs 3 or more frames with
  // non-collinear centres; otherwise equal to the absolute errors and `alignment` is nullopt.
  std::vector<double> aligned_rotation_deg, aligned_translation_m;
  std::optional<Sim3d> alignment;  // estimated -> true
};

// Requires equally long, non-empty inputs (same frame order).
CameraErrors EvaluateCameraPoses(const std::vector<Rigid3d>& estimated_world_from_camera,
                                 const std::vector<Rigid3d>& true_world_from_camera);

// The true per-frame error of kinematic poses made as synth/pose_noise.h makes them
// (kinematic_i = true_i * hand_eye * noise_i): the RMS per axis of the noise's rotation vector
// (degrees) and translation (metres), the spread the arm's accuracy estimate is compared with.
struct NoiseSpread {
  double rotation_deg = 0, translation_m = 0;
};
NoiseSpread KinematicNoiseSpread(const std::vector<Rigid3d>& true_world_from_camera,
                                 const std::vector<Rigid3d>& kinematic_world_from_camera,
                                 const Rigid3d& true_camera_from_kinematic_camera);

}  // namespace mvf
