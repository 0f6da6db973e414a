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
#include "mvf/io/capture.h"
#include "mvf/recon/tracks.h"
#include "mvf/util/options.h"

namespace mvf {

struct BundleAdjustmentOptions {
  bool estimate_hand_eye = true;  // the shared offset; false: hand_eye stays identity
  // A weak prior on the hand-eye offset (how far the calibration may be off), per axis, > 0. It
  // matters only where the images cannot tell the offset: when every optical axis passes through
  // one point at one distance (a ring), moving all cameras along their axes equals scaling the
  // world, and the translation along the axis is left to this prior. Its tail is heavy (a Cauchy
  // loss on the offset in these sigmas): mounts 5-10 cm off their nominal calibration are common,
  // and where the images do tell such an offset the prior pulls it back by little (a 7 cm / 1 deg
  // mount: 1.30 -> 0.27 mm from the information limit's, pose_benchmark's faults table).
  double hand_eye_prior_rotation_deg = 2.0;
  double hand_eye_prior_translation_m = 0.02;
  double loss_scale_px = 1.0;     // Huber loss on reprojection errors, pixels, > 0
  // Huber loss on each frame's prior residual (its 6 components in sigmas): a frame far off its
  // prior pulls the shared hand-eye offset (and with it every frame) no harder than this. > 0
  double prior_loss_sigmas = 5.0;
  int max_iterations = 50;        // Levenberg-Marquardt iterations, >= 1
  // Ceres's threads (its own pool, beside TBB's), 0 = all cores. One by default: on two cores a
  // second one made every part of the solve slower, not faster (the Schur elimination 2.6x,
  // locking the reduced system's cells), the same iterations to the digit: 60 frames 2.45 ->
  // 1.55 s, 120 at 1280x720 8.0 -> 5.3 s; and one leaves the other core to the work that fills
  // it (scene/level_stage.h's KeypointsAhead). >= 0
  int num_threads = 1;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(BundleAdjustmentOptions);

struct BundleAdjustmentProblem {
  std::vector<Rigid3d> kinematic_world_from_camera;  // fixed priors
  PoseAccuracy prior{0.3, 0.003};                    // their accuracy (both > 0)
  std::vector<const Camera*> cameras;                // per frame
  std::vector<Track> tracks;
  std::vector<Eigen::Vector3d> points;               // per track, world; refined in place
  std::vector<std::vector<Eigen::Vector2d>> keypoints;  // per frame, pixels
  // Per frame, a factor on the prior sigmas (empty: 1 for all): a frame whose kinematic pose was
  // replaced by a resection (pose_refinement.cc) is held by its images, not by that pose.
  std::vector<double> prior_scale;
};

struct BundleAdjustmentResult {
  std::vector<Rigid3d> world_from_camera;  // refined
  Rigid3d kinematic_camera_from_camera;    // the estimated hand-eye offset
  std::vector<Rigid3d> deltas;             // per frame
  double initial_rms_px = 0, final_rms_px = 0;  // over all observations, lower is better
  int iterations = 0;
  bool converged = false;
};

// Runs LM from `start`'s deltas and hand-eye offset (identity without one; with one, LM's first
// steps are Gauss-Newton's: bundle_adjustment.cc); refines problem.points.
BundleAdjustmentResult RunBundleAdjustment(BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options,
                                           const BundleAdjustmentResult* start = nullptr);

}  // namespace mvf
