#include "mvf/geometry/sim3d.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(EstimateSimilarity, RecoversAKnownSimilarity) {
  Rng rng(testing::TestSeed());
  Sim3d truth;
  truth.scale = 1.7;
  truth.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 0.5).normalized()));
  truth.translation = Eigen::Vector3d(0.3, -0.1, 2);
  Eigen::Matrix3Xd source(3, 20), target(3, 20);
  for (int k = 0; k < 20; ++k) {
    source.col(k) = rng.NormalVector3(1);
    target.col(k) = truth * Eigen::Vector3d(source.col(k));
  }
  const std::optional<Sim3d> found = EstimateSimilarity(source, target);
  ASSERT_TRUE(found);
  EXPECT_NEAR(found->scale, truth.scale, 1e-12);
  EXPECT_LT(found->rotation.angularDistance(truth.rotation), 1e-12);
  EXPECT_THAT(found->translation, testing::MatrixNear(truth.translation, 1e-12));
}

TEST(EstimateSimilarity, UndeterminedForCollinearOrTooFewPoints) {
  Eigen::Matrix3Xd line(3, 5);
  for (int k = 0; k < 5; ++k) line.col(k) = Eigen::Vector3d(k, 2 * k, 0);
  EXPECT_FALSE(EstimateSimilarity(line, line));
  EXPECT_FALSE(EstimateSimilarity(line.leftCols(2), line.leftCols(2)));
}

TEST(Sim3d, MovesPosesByCentreAndOrientation) {
  Sim3d s;
  s.scale = 2;
  s.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  s.translation = Eigen::Vector3d(1, 0, 0);
  const Rigid3d moved = s * Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  EXPECT_THAT(moved.translation, testing::MatrixNear(Eigen::Vector3d(1, 2, 0), 1e-12));
  EXPECT_NEAR(moved.rotation.angularDistance(s.rotation), 0, 1e-12);
}

}  // namespace
}  // namespace mvf
