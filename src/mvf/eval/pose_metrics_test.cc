#include "mvf/eval/pose_metrics.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Points on a cylinder of radius 3 cm and height 10 cm about z, and an off-axis marker point.
std::vector<Eigen::Vector3d> CylinderPoints() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 72; ++i) {
    for (int j = 0; j <= 10; ++j) {
      const double a = 2 * M_PI * i / 72;
      points.emplace_back(0.03 * std::cos(a), 0.03 * std::sin(a), -0.05 + 0.01 * j);
    }
  }
  return points;
}

TEST(AddError, TranslationOffsetIsTheError) {
  const Rigid3d truth = Rigid3d::FromRotationVector({0.1, 0.2, 0.3}, {0.1, 0, 0.5});
  Rigid3d estimate = truth;
  estimate.translation += Eigen::Vector3d(0.003, -0.004, 0);
  EXPECT_NEAR(AddError(CylinderPoints(), truth, estimate, false), 0.005, 1e-12);
}

TEST(EvaluatePoses, SymmetricObjectScoresByAddS) {
  const Rigid3d truth = Rigid3d::FromRotationVector({0.1, 0.2, 0.3}, {0.1, 0, 0.5});
  // Turned by 40 degrees about its own axis: ADD is centimetres, ADD-S nearly zero.
  const Rigid3d turned = truth * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())),
                                         Eigen::Vector3d::Zero());
  EXPECT_GT(AddError(CylinderPoints(), truth, turned, false), 0.02);
  const PoseMetrics metrics = EvaluatePoses({{"can", truth}}, {{"can", turned}}, {{"can", CylinderPoints(), true}});
  ASSERT_EQ(metrics.matches.size(), 1u);
  EXPECT_LT(metrics.matches[0].add_m, 0.0015);  // the 5-degree sampling of the test points
  EXPECT_LT(metrics.matches[0].rotation_deg, 1e-6);  // the axes agree
  EXPECT_DOUBLE_EQ(metrics.accuracy_2cm, 1.0);
}

TEST(EvaluatePoses, MissedAndWrongClassCountAsFailures) {
  const Rigid3d a({1, 0, 0, 0}, {0, 0, 0});
  const Rigid3d b({1, 0, 0, 0}, {0.5, 0, 0});
  const std::vector<PoseEvalModel> models = {{"can", CylinderPoints(), true}, {"box", CylinderPoints(), false}};
  // Two cans, one found; a box predicted where there is none.
  const PoseMetrics metrics = EvaluatePoses({{"can", a}, {"can", b}}, {{"can", b}, {"box", a}}, models);
  EXPECT_EQ(metrics.matches[0].predicted, -1);
  EXPECT_EQ(metrics.matches[1].predicted, 0);
  EXPECT_EQ(metrics.num_false_positives, 1);
  EXPECT_DOUBLE_EQ(metrics.accuracy_2cm, 0.5);
  EXPECT_NEAR(metrics.auc, 0.5, 0.01);
}

}  // namespace
}  // namespace mvf
