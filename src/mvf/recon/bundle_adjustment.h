// Bundle adjustment anchored on the kinematic poses (Ceres).
//
// Model: world_from_camera_i = kinematic_world_from_camera_i * delta_i * hand_eye, where delta_i
// is the small per-frame error of the arm (a prior residual ties it to identity, weighted by the
// stated accuracy) and hand_eye = kinematic_camera_from_camera is one unknown shared by all frames:
// the constant error of the hand-eye calibration. The priors keep the result in the robot's
// world frame and fix the gauge. Intrinsics are fixed.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/tracks.h"
#include "mvf/util/options.h"

namespace mvf {

struct BundleAdjustmentOptions {
  double prior_rotation_sigma_deg = 0.3;    // per-frame kinematic rotation accuracy, per axis, > 0
  double prior_translation_sigma_m = 0.003;  // per-frame kinematic translation accuracy, per axis, > 0
  bool estimate_hand_eye = true;  // the shared offset; false: hand_eye stays identity
  // A weak prior on the hand-eye offset (how far the calibration may be off), per axis, > 0. It
  // matters only where the images cannot tell the offset: when every optical axis passes through
  // one point at one distance (a ring), moving all cameras along their axes equals scaling the
  // world, and the translation along the axis is left to this prior.
  double hand_eye_prior_rotation_deg = 2.0;
  double hand_eye_prior_translation_m = 0.02;
  double loss_scale_px = 1.0;     // Huber loss on reprojection errors, pixels, > 0
  int max_iterations = 50;        // Levenberg-Marquardt iterations, >= 1
  int num_threads = 0;            // 0 = all cores
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(BundleAdjustmentOptions);

struct BundleAdjustmentProblem {
  std::vector<Rigid3d> kinematic_world_from_camera;  // fixed priors
  std::vector<const Camera*> cameras;                // per frame
  std::vector<Track> tracks;
  std::vector<Eigen::Vector3d> points;               // per track, world; refined in place
  std::vector<std::vector<Eigen::Vector2d>> keypoints;  // per frame, pixels
};

struct BundleAdjustmentResult {
  std::vector<Rigid3d> world_from_camera;  // refined
  Rigid3d kinematic_camera_from_camera;    // the estimated hand-eye offset
  std::vector<Rigid3d> deltas;             // per frame
  double initial_rms_px = 0, final_rms_px = 0;  // over all observations, lower is better
  int iterations = 0;
  bool converged = false;
};

// Runs LM from deltas = identity and hand_eye = `initial_hand_eye`; refines problem.points.
BundleAdjustmentResult RunBundleAdjustment(BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options,
                                           const Rigid3d& initial_hand_eye = Rigid3d());

}  // namespace mvf
