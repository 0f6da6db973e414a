#include "mvf/recon/bundle_adjustment.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A ring of cameras at one distance from the origin, all looking at it, seeing points scattered
// around it; keypoints are the exact projections plus 0.3 px noise, the kinematic poses exact.
BundleAdjustmentProblem RingProblem(const Camera& camera, Rng& rng) {
  BundleAdjustmentProblem problem;
  const int frames = 16;
  for (int i = 0; i < frames; ++i) {
    const double a = 2 * M_PI * i / frames;
    problem.kinematic_world_from_camera.push_back(
        LookAt({0.5 * std::cos(a), 0.5 * std::sin(a), 0.25}, {0, 0, 0}, Eigen::Vector3d::UnitZ()));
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

}  // namespace
}  // namespace mvf
