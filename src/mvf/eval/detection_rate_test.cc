#include "mvf/eval/detection_rate.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

Primitive BoxAt(double x) { return Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {x, 0, 0.05}), {0.1, 0.08, 0.1}); }

// Two unknown objects and two known ones. Level 2 finds both unknown ones and one known one (its
// solid later explained by the known object); Level 3 finds both known objects, one of them as
// a cuboid twice too large in every direction (not a detection by the Level 2 rule).
TEST(EvaluateDetectionRates, CountsEachModuleAndTheUnion) {
  const std::vector<Primitive> unknown = {BoxAt(0), BoxAt(0.3)};
  const std::vector<Primitive> known = {BoxAt(0.6), BoxAt(0.9)};
  const std::vector<Primitive> all_primitives = {BoxAt(0.005), BoxAt(0.3), BoxAt(0.6)};
  const std::vector<Primitive> kept = {BoxAt(0.005), BoxAt(0.3)};
  const Primitive too_large = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.9, 0, 0.05}), {0.2, 0.16, 0.2});
  const DetectionRates rates = EvaluateDetectionRates(unknown, known, all_primitives, kept, {BoxAt(0.6), too_large});
  EXPECT_EQ(rates.num_objects, 4);
  EXPECT_EQ(rates.primitives_detected, 3);
  EXPECT_EQ(rates.known_detected, 1);
  EXPECT_EQ(rates.integrated_detected, 3);
  EXPECT_DOUBLE_EQ(rates.primitives_rate, 0.75);
  EXPECT_DOUBLE_EQ(rates.known_rate, 0.25);
  EXPECT_DOUBLE_EQ(rates.integrated_rate, 0.75);
}

TEST(EvaluateDetectionRates, TheUnionCountsAnObjectOnce) {
  const DetectionRates rates = EvaluateDetectionRates({}, {BoxAt(0)}, {BoxAt(0)}, {BoxAt(0)}, {BoxAt(0)});
  EXPECT_EQ(rates.integrated_detected, 1);
  EXPECT_DOUBLE_EQ(rates.integrated_rate, 1.0);
}

}  // namespace
}  // namespace mvf
