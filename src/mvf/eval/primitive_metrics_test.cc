#include "mvf/eval/primitive_metrics.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

const Primitive kBox = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, 0.05}), {0.1, 0.08, 0.1});
const Primitive kCan = Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.3, 0, 0.06}), 0.04, 0.12);

TEST(EvaluatePrimitives, PerfectPredictionsScoreOne) {
  const PrimitiveMetrics m = EvaluatePrimitives({kBox, kCan}, {kCan, kBox}, {}, {}, std::nullopt);
  EXPECT_EQ(m.num_detected, 2);
  EXPECT_EQ(m.detection_rate, 1.0);
  EXPECT_EQ(m.type_accuracy, 1.0);
  EXPECT_EQ(m.num_false_positives, 0);
  EXPECT_LT(m.matches[0].add_s_m, 0.002);  // surface sampling only
  EXPECT_GT(m.add_s.auc, 0.97);
  EXPECT_EQ(m.add_s_accuracy_2cm, 1.0);
}

TEST(EvaluatePrimitives, ShiftWrongTypeMissAndFalsePositive) {
  Primitive shifted = kBox;
  shifted.world_from_shape.translation.x() += 0.02;
  const Primitive wrong_type = Primitive::Cuboid(kCan.world_from_shape, kCan.size);
  const Primitive far_away = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {1, 1, 0.05}), {0.1, 0.1, 0.1});
  const Primitive on_known = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-1, 1, 0.05}), {0.1, 0.1, 0.1});
  const Primitive missed = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 1, 0.05}), {0.1, 0.1, 0.1});
  const PrimitiveMetrics m =
      EvaluatePrimitives({kBox, kCan, missed}, {shifted, wrong_type, far_away, on_known}, {}, {on_known}, std::nullopt);
  EXPECT_TRUE(m.matches[0].detected);  // 80% of the box covered
  EXPECT_NEAR(m.matches[0].coverage, 0.8, 0.03);
  EXPECT_NEAR(m.matches[0].centre_error_m, 0.02, 1e-9);
  EXPECT_TRUE(m.matches[1].detected);
  EXPECT_FALSE(m.matches[1].type_correct);
  EXPECT_EQ(m.matches[2].prediction, -1);
  EXPECT_TRUE(std::isinf(m.matches[2].add_s_m));
  EXPECT_EQ(m.num_detected, 2);
  EXPECT_EQ(m.type_accuracy, 0.5);
  EXPECT_EQ(m.num_false_positives, 1);  // far_away; on_known overlaps a known object
  EXPECT_LT(m.add_s.auc, 2.0 / 3);      // the missed object never counts
}

TEST(EvaluatePrimitives, TooLargeAPredictionIsNoDetection) {
  const Primitive huge = Primitive::Cuboid(kBox.world_from_shape, 2 * kBox.size);
  const PrimitiveMetrics m = EvaluatePrimitives({kBox}, {huge}, {}, {}, std::nullopt);
  EXPECT_EQ(m.matches[0].coverage, 1.0);
  EXPECT_FALSE(m.matches[0].detected);
}

TEST(AccuracyCurve, AreaOfAStepAndOfFailures) {
  const AccuracyCurve curve = ComputeAccuracyCurve({0.05, INFINITY}, 0.1, 300);
  EXPECT_NEAR(curve.auc, 0.5 * 0.5, 0.01);
  EXPECT_EQ(curve.accuracy.back(), 0.5);
  EXPECT_EQ(AccuracyAt({0.01, 0.03}, 0.02), 0.5);
}

}  // namespace
}  // namespace mvf
