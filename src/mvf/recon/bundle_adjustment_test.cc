#include "mvf/recon/bundle_adjustment.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A ring of cameras at one distance from the origin, all looking at it, seeing points scattered
// around it; keypoints are the exact projections plus 0.3 px noise, the kinematic poses exact.
// With `uneven`, each camera's distance and height vary (0.4-0.6 m, 0.15-0.35 m), so that moving
// the cameras along their axes is no longer a change of scale.
BundleAdjustmentProblem RingProblem(const Camera& camera, Rng& rng, bool uneven = false) {
  BundleAdjustmentProblem problem;
  const int frames = 16;
  for (int i = 0; i < frames; ++i) {
    const double a = 2 * M_PI * i / frames;
    const double radius = uneven ? rng.Uniform(0.4, 0.6) : 0.5, height = uneven ? rng.Uniform(0.15, 0.35) : 0.25;
    problem.kinematic_world_from_camera.push_back(
        LookAt({radius * std::cos(a), radius * std::sin(a), height}, {0, 0, 0}, Eigen::Vector3d::UnitZ()));
    problem.cameras.push_back(&camera);
  }
  problem.keypoints.resize(frames);
  for (int t = 0; t < 400; ++t) {
    const Eigen::Vector3d point = rng.NormalVector3(0.05);
    Track track;
    for (int i = 0; i < frames; ++i) {
      const Eigen::Vector3d in_camera = problem.kinematic_world_from_camera[i].Inverse() * point;
      const Eigen::Vector2d pixel = camera.Project(in_camera) + Eigen::Vector2d(rng.Normal(0, 0.3), rng.Normal(0, 0.3));
      if (!camera.InImage(pixel)) continue;
      track.observations.push_back({i, static_cast<int>(problem.keypoints[i].size())});
      problem.keypoints[i].push_back(pixel);
    }
    problem.tracks.push_back(track);
    problem.points.push_back(point + rng.NormalVector3(0.002));
  }
  return problem;
}

TEST(RunBundleAdjustment, HandEyePriorHoldsTheOffsetARingCannotObserve) {
  Rng rng(testing::TestSeed());
  Camera camera = Camera::Pinhole(640, 480, 600);
  // Start 5 cm off along the optical axis: on a ring that is a pure change of scale, so the
  // images pull it nowhere and only the prior brings it back.
  const Rigid3d start({1, 0, 0, 0}, {0, 0, 0.05});
  BundleAdjustmentProblem problem = RingProblem(camera, rng);
  BundleAdjustmentResult from;
  from.deltas.assign(problem.kinematic_world_from_camera.size(), Rigid3d());
  from.kinematic_camera_from_camera = start;
  const BundleAdjustmentResult result = RunBundleAdjustment(problem, BundleAdjustmentOptions(), &from);
  EXPECT_LT(result.final_rms_px, 0.5);
  EXPECT_LT(result.kinematic_camera_from_camera.translation.norm(), 0.002);
  for (const Rigid3d& pose : result.world_from_camera) {
    EXPECT_THAT(pose, testing::Rigid3dNear(problem.kinematic_world_from_camera[&pose - &result.world_from_camera[0]],
                                           0.1, 0.003));
  }
}

// A camera mount 7 cm / 1 deg from its nominal calibration, mostly along the optical axis (what
// the weak hand-eye prior holds alone on an even ring), on an uneven ring whose images tell it:
// the prior's heavy tail lets the images have it (0.012 deg / 0.50 mm off here; the Gaussian
// prior of 2 cm it had before held it 10.1 mm short).
TEST(RunBundleAdjustment, AMountFarFromItsCalibrationIsFoundWhereTheImagesTellIt) {
  Rng rng(testing::TestSeed());
  const Camera camera = Camera::Pinhole(640, 480, 600);
  BundleAdjustmentProblem problem = RingProblem(camera, rng, /*uneven=*/true);
  const Rigid3d hand_eye = Rigid3d::FromRotationVector(Eigen::Vector3d(0.012, -0.01, 0.008), {0.02, -0.015, 0.065});
  for (Rigid3d& pose : problem.kinematic_world_from_camera) pose = pose * hand_eye.Inverse();
  const BundleAdjustmentResult result = RunBundleAdjustment(problem, BundleAdjustmentOptions());
  EXPECT_LT(RotationDistanceDeg(result.kinematic_camera_from_camera, hand_eye), 0.05);
  EXPECT_LT((result.kinematic_camera_from_camera.translation - hand_eye.translation).norm(), 0.001);
}

// Exact keypoints of a distorted camera, the kinematic poses off by a known per-frame error of up
// to ~2 deg / 2 cm and a hand-eye offset of 1 deg / 1 cm, priors too wide to pull: the adjustment
// lands on the exact reprojection, which it does in so few iterations only with correct
// derivatives (recon/bundle_adjustment.cc writes them by hand).
TEST(RunBundleAdjustment, ReachesTheExactSolutionFromAFewDegreesOff) {
  Rng rng(testing::TestSeed());
  Camera camera = Camera::Pinhole(640, 480, 600);
  camera.distortion = {-0.2, 0.05, 0.001, -0.001, 0};
  BundleAdjustmentProblem problem = RingProblem(camera, rng);
  const Rigid3d hand_eye = Rigid3d::FromRotationVector(Eigen::Vector3d(0.01, -0.012, 0.008), {0.006, -0.005, 0.004});
  std::vector<Rigid3d> truth;
  for (std::size_t i = 0; i < problem.kinematic_world_from_camera.size(); ++i) {
    truth.push_back(problem.kinematic_world_from_camera[i]);
    const Rigid3d delta = Rigid3d::FromRotationVector(rng.NormalVector3(0.02), rng.NormalVector3(0.01));
    // truth = kinematic * delta * hand_eye
    problem.kinematic_world_from_camera[i] = truth[i] * (delta * hand_eye).Inverse();
  }
  for (std::size_t t = 0; t < problem.tracks.size(); ++t) {
    for (const Observation& o : problem.tracks[t].observations) {
      problem.keypoints[o.frame][o.keypoint] = camera.Project(truth[o.frame].Inverse() * problem.points[t]);
    }
    problem.points[t] += rng.NormalVector3(0.005);
  }
  problem.prior = {20.0, 0.2};
  BundleAdjustmentOptions options;
  options.hand_eye_prior_rotation_deg = 20;
  options.hand_eye_prior_translation_m = 0.2;
  const BundleAdjustmentResult result = RunBundleAdjustment(problem, options);
  EXPECT_GT(result.initial_rms_px, 10);
  EXPECT_LT(result.final_rms_px, 1e-4);
  EXPECT_TRUE(result.converged);
  EXPECT_LE(result.iterations, 25);  // 23 with Ceres's automatic derivatives, to the same 1.7e-5 px
}

// The later rounds of pose refinement start from the previous round's result with other priors
// (the estimated accuracy): from there LM's first step is Gauss-Newton's, so the round takes a
// step or two, and lands near where a cold start with those priors does: within 0.003 deg /
// 0.04 mm here, what Ceres's function tolerance (1e-6) leaves unconverged along the directions
// that mainly the priors fix (1e-8 brings both to within 0.001 deg / 0.01 mm, for 5 and 7
// iterations instead of 3 and 7). The ring is uneven: on an even one, the scale is left to the
// weak hand-eye prior and both starts stop 0.7 mm apart along it.
TEST(RunBundleAdjustment, AWarmStartTakesAFewStepsToTheColdStartsSolution) {
  Rng rng(testing::TestSeed());
  const Camera camera = Camera::Pinhole(640, 480, 600);
  BundleAdjustmentProblem problem = RingProblem(camera, rng, /*uneven=*/true);
  for (Rigid3d& pose : problem.kinematic_world_from_camera) {
    pose = pose * Rigid3d::FromRotationVector(rng.NormalVector3(0.005), rng.NormalVector3(0.003));
  }
  BundleAdjustmentProblem first_problem = problem;
  const BundleAdjustmentResult first = RunBundleAdjustment(first_problem, BundleAdjustmentOptions());
  problem.prior = {0.15, 0.0015};
  BundleAdjustmentProblem warm_problem = problem;
  warm_problem.points = first_problem.points;
  const BundleAdjustmentResult warm = RunBundleAdjustment(warm_problem, BundleAdjustmentOptions(), &first);
  const BundleAdjustmentResult cold = RunBundleAdjustment(problem, BundleAdjustmentOptions());
  EXPECT_GT(cold.iterations, 5);
  EXPECT_LE(warm.iterations, 3);  // iteration 0 (the start) and at most two steps
  for (std::size_t i = 0; i < cold.world_from_camera.size(); ++i) {
    EXPECT_THAT(warm.world_from_camera[i], testing::Rigid3dNear(cold.world_from_camera[i], 0.005, 5e-5));
  }
}

}  // namespace
}  // namespace mvf
