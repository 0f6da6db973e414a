#include "mvf/recon/placement_accuracy.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mvf/eval/information_limit.h"
#include "mvf/synth/pose_noise.h"

namespace mvf {
namespace {

// 60 cameras on an arc over the table, nearer towards its end, looking at points around the
// table's centre (a ring of one radius about one point would leave the hand-eye offset along the
// axes to its prior, which the information limit has not).
std::vector<Rigid3d> ArcPath() {
  std::vector<Rigid3d> path;
  for (int i = 0; i < 60; ++i) {
    const double azimuth = (-60.0 + 2.0 * i) * kDegToRad, radius = 0.55 - 0.2 * i / 59.0;
    const Eigen::Vector3d eye(0.5 + radius * std::cos(azimuth), radius * std::sin(azimuth), 0.3 + 0.15 * std::sin(3 * azimuth));
    const Eigen::Vector3d target(0.5 + 0.1 * std::sin(2 * azimuth), 0.1 * std::cos(azimuth), 0);
    path.push_back(LookAt(eye, target, Eigen::Vector3d::UnitZ()));
  }
  return path;
}

struct Calibration {
  double actual_mean_square_m2 = 0, predicted_mean_square_m2 = 0;  // of the position error's norm
  double correlation = 0;                                          // the mean estimate
  int flagged = 0;  // draws whose median frame is predicted no better than the arm
};

// Over `draws` arms: the true relative geometry placed by the priors alone (the information
// limit: what a perfect use of the images leaves), its error against what EstimatePlacementAccuracy
// predicts for it.
Calibration Calibrate(double smooth_frames, int draws) {
  const std::vector<Rigid3d> truth = ArcPath();
  PoseNoiseOptions noise;
  noise.smooth_frames = smooth_frames;
  Rng rng(11);
  Calibration calibration;
  for (int draw = 0; draw < draws; ++draw) {
    const NoisyPoses noisy = ApplyKinematicNoise(truth, noise, rng);
    PlacementInput input;
    input.kinematic_world_from_camera = &noisy.kinematic_world_from_camera;
    const std::vector<Rigid3d> placed =
        InformationLimitPoses(truth, noisy.kinematic_world_from_camera, InformationLimitOptions(), &input.kinematic_camera_from_camera);
    input.world_from_camera = &placed;
    for (int f = 0; f < 60; ++f) input.frames.push_back(f);
    input.prior = {noise.rotation_sigma_deg, noise.translation_sigma_m};
    input.hand_eye_prior = PoseAccuracy{100, 1};  // the limit has none
    const PlacementAccuracy accuracy = EstimatePlacementAccuracy(input);
    for (int f = 0; f < 60; ++f) {
      calibration.actual_mean_square_m2 += (placed[f].translation - truth[f].translation).squaredNorm() / (60.0 * draws);
      calibration.predicted_mean_square_m2 += 3 * std::pow(accuracy.frames[f].translation_m, 2) / (60.0 * draws);
    }
    calibration.correlation += accuracy.correlation / draws;
    calibration.flagged += accuracy.median.translation_m >= noise.translation_sigma_m;
  }
  return calibration;
}

// Independent arm errors: 60 frames place the scan better than the arm placed each frame (RMS
// 4.3 mm against 5.2), and the prediction says so (4.6 mm; within 25% in mean square over 40
// arms), flagging 1 of the 40.
TEST(EstimatePlacementAccuracy, PredictsThePlacementOfIndependentArmErrors) {
  const Calibration calibration = Calibrate(0, 40);
  EXPECT_LT(calibration.actual_mean_square_m2, 0.8 * 3 * 0.003 * 0.003);
  EXPECT_NEAR(calibration.predicted_mean_square_m2 / calibration.actual_mean_square_m2, 1.0, 0.25);
  EXPECT_LT(calibration.correlation, 0.05);
  EXPECT_LE(calibration.flagged, 2);
}

// Errors smooth over 10 frames (correlation exp(-1/10) = 0.905): the same frames place the scan
// more than twice worse than the arm placed each frame (RMS 12.0 mm), and the prediction says that
// too (12.2 mm, correlation 0.92), flagging all 40.
TEST(EstimatePlacementAccuracy, PredictsThePlacementOfSmoothArmErrors) {
  const Calibration calibration = Calibrate(10, 40);
  EXPECT_GT(calibration.actual_mean_square_m2, 4 * 3 * 0.003 * 0.003);
  EXPECT_NEAR(calibration.predicted_mean_square_m2 / calibration.actual_mean_square_m2, 1.0, 0.25);
  EXPECT_NEAR(calibration.correlation, 0.905, 0.05);
  EXPECT_GE(calibration.flagged, 38);
}

}  // namespace
}  // namespace mvf
