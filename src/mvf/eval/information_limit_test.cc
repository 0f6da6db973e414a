#include "mvf/eval/information_limit.h"

#include <gtest/gtest.h>

#include "mvf/eval/camera_errors.h"
#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

std::vector<Rigid3d> RingOfCameras(Rng& rng) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 40; ++i) {
    const double azimuth = 0.1 * i;
    const Rigid3d look = LookAt({0.5 * std::cos(azimuth), 0.5 * std::sin(azimuth), 0.3 + 0.2 * std::sin(3 * azimuth)},
                                {0, 0, 0}, Eigen::Vector3d::UnitZ());
    // Varied roll about the optical axis makes the hand-eye offset observable.
    poses.push_back(look * Rigid3d::FromRotationVector({0, 0, rng.Uniform(-0.6, 0.6)}, Eigen::Vector3d::Zero()));
  }
  return poses;
}

TEST(InformationLimitPoses, ExactWhenPriorsDifferByAConstantHandEyeOffset) {
  Rng rng(testing::TestSeed());
  const std::vector<Rigid3d> truth = RingOfCameras(rng);
  const Rigid3d offset = Rigid3d::FromRotationVector({0.01, -0.005, 0.008}, {0.005, -0.003, 0.002});
  std::vector<Rigid3d> kinematic;
  for (const Rigid3d& t : truth) kinematic.push_back(t * offset);
  const std::vector<Rigid3d> placed = InformationLimitPoses(truth, kinematic, InformationLimitOptions());
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_THAT(placed[i], testing::Rigid3dNear(truth[i], 1e-4, 1e-6));
}

TEST(InformationLimitPoses, WithoutHandEyeTheOffsetBecomesError) {
  Rng rng(testing::TestSeed());
  const std::vector<Rigid3d> truth = RingOfCameras(rng);
  const Rigid3d offset = Rigid3d::FromRotationVector({0.01, 0, 0}, {0.005, 0, 0});
  std::vector<Rigid3d> kinematic;
  for (const Rigid3d& t : truth) kinematic.push_back(t * offset);
  InformationLimitOptions options;
  options.estimate_hand_eye = false;
  const CameraErrors errors = EvaluateCameraPoses(InformationLimitPoses(truth, kinematic, options), truth);
  EXPECT_GT(ComputeErrorStats(errors.rotation_deg).median, 0.05);
}

}  // namespace
}  // namespace mvf
