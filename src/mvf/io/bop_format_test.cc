#include "mvf/io/bop_format.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace mvf {
namespace {

TEST(BopFormat, NamesIdsAsBopDoes) {
  EXPECT_EQ(bop::Id6(42), "000042");
  EXPECT_EQ(bop::ObjectName(7), "obj_000007");
  EXPECT_EQ(bop::ModelFileName(7), "obj_000007.ply");
  EXPECT_EQ(bop::ObjectIdOfName("obj_000007"), 7);
  EXPECT_EQ(bop::ObjectIdOfName(bop::ObjectName(123456)), 123456);
  for (const char* other : {"obj_7", "obj_00000x", "Ketchup", "obj_0000007", "box_000007"}) {
    EXPECT_EQ(bop::ObjectIdOfName(other), std::nullopt) << other;
  }
}

TEST(BopFormat, WritesRotationsRowMajorAndTranslationsInMillimetres) {
  Eigen::Matrix3d rotation;
  rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_EQ(bop::RotationJson(rotation), nlohmann::json({0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0}));
  EXPECT_EQ(bop::MillimetresJson({0.25, -0.5, 1.0}), nlohmann::json({250.0, -500.0, 1000.0}));
  EXPECT_DOUBLE_EQ(1234.0 * bop::kMetresPerMillimetre, 1.234);
}

}  // namespace
}  // namespace mvf
