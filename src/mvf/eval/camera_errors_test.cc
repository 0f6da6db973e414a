#include "mvf/eval/camera_errors.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

std::vector<Rigid3d> RandomPoses(Rng& rng, int n) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < n; ++i) poses.push_back(Rigid3d::FromRotationVector(rng.NormalVector3(1), rng.NormalVector3(0.5)));
  return poses;
}

TEST(EvaluateCameraPoses, IdenticalPosesHaveZeroError) {
  Rng rng(testing::TestSeed());
  const std::vector<Rigid3d> poses = RandomPoses(rng, 10);
  const CameraErrors errors = EvaluateCameraPoses(poses, poses);
  EXPECT_LT(ComputeErrorStats(errors.rotation_deg).max, 1e-6);
  EXPECT_LT(ComputeErrorStats(errors.aligned_translation_m).max, 1e-9);
  ASSERT_TRUE(errors.alignment);
  EXPECT_NEAR(errors.alignment->scale, 1, 1e-9);
}

TEST(EvaluateCameraPoses, AlignmentRemovesAWorldSimilarityButAbsoluteErrorsSeeIt) {
  Rng rng(testing::TestSeed());
  const std::vector<Rigid3d> truth = RandomPoses(rng, 12);
  // The estimate is the truth seen from another world frame, at another scale.
  const Eigen::Quaterniond r(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d t(0.1, -0.2, 0.05);
  const double s = 1.3;
  std::vector<Rigid3d> estimated;
  for (const Rigid3d& pose : truth) estimated.push_back(Rigid3d(r * pose.rotation, s * (r * pose.translation) + t));
  const CameraErrors errors = EvaluateCameraPoses(estimated, truth);
  EXPECT_LT(ComputeErrorStats(errors.aligned_rotation_deg).max, 1e-6);
  EXPECT_LT(ComputeErrorStats(errors.aligned_translation_m).max, 1e-9);
  EXPECT_NEAR(errors.alignment->scale, 1 / s, 1e-9);
  EXPECT_NEAR(ComputeErrorStats(errors.rotation_deg).mean, 0.2 * 180 / M_PI, 1e-6);
}

TEST(ComputeErrorStats, MeanMedianMax) {
  const ErrorStats stats = ComputeErrorStats({4, 1, 3, 2});
  EXPECT_EQ(stats.mean, 2.5);
  EXPECT_EQ(stats.median, 2.5);
  EXPECT_EQ(stats.max, 4);
  EXPECT_EQ(stats.p90, 4);
  std::vector<double> ten(10);
  for (int i = 0; i < 10; ++i) ten[i] = i + 1;
  EXPECT_EQ(ComputeErrorStats(ten).p90, 9);
}

}  // namespace
}  // namespace mvf
