#include "mvf/geometry/primitive.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(Primitive, RayHitsCuboidFaceAtAnalyticDistance) {
  const Primitive box = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, 1}), {0.2, 0.4, 0.6});
  const std::optional<double> t = box.IntersectRay({0, 0, 3}, {0, 0, -1});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 3 - 1.3, 1e-12);
  EXPECT_FALSE(box.IntersectRay({1, 0, 3}, {0, 0, -1}));
}

TEST(Primitive, RayHitsLyingCylinderSide) {
  // Axis along world x (rotate z onto x), radius 0.05, centre at height 0.05.
  const Rigid3d world_from_shape(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())), {0, 0, 0.05});
  const Primitive cylinder = Primitive::Cylinder(world_from_shape, 0.05, 0.3);
  const std::optional<double> t = cylinder.IntersectRay({0.1, 0, 1}, {0, 0, -2});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, (1 - 0.1) / 2, 1e-12);
  EXPECT_FALSE(cylinder.IntersectRay({0.2, 0, 1}, {0, 0, -1}));  // beyond the end cap
}

TEST(Primitive, IntersectionsLieOnSurfaceAndAgreeWithContains) {
  Rng rng(testing::TestSeed());
  const Rigid3d pose = Rigid3d::FromRotationVector(rng.NormalVector3(1), rng.NormalVector3(0.1));
  for (const Primitive& shape :
       {Primitive::Cuboid(pose, {0.1, 0.2, 0.15}), Primitive::Cylinder(pose, 0.04, 0.12)}) {
    int hits = 0;
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d origin = pose.translation + rng.NormalVector3(1).normalized();
      const Eigen::Vector3d direction =
          (pose.translation + rng.NormalVector3(0.05) - origin).normalized();
      const std::optional<double> t = shape.IntersectRay(origin, direction);
      if (!t) continue;
      ++hits;
      const Eigen::Vector3d p = origin + *t * direction;
      EXPECT_TRUE(shape.Contains(p + 1e-9 * direction));
      EXPECT_FALSE(shape.Contains(p - 1e-6 * direction));
    }
    EXPECT_GT(hits, 100);
  }
}

TEST(Primitive, SignedDistanceIsZeroOnTheSurfaceAndSignedByContains) {
  Rng rng(testing::TestSeed());
  const Rigid3d pose = Rigid3d::FromRotationVector(rng.NormalVector3(1), rng.NormalVector3(0.1));
  for (const Primitive& shape :
       {Primitive::Cuboid(pose, {0.1, 0.2, 0.15}), Primitive::Cylinder(pose, 0.04, 0.12)}) {
    for (const Eigen::Vector3f& v : shape.ToMesh(256).vertices) EXPECT_NEAR(shape.SignedDistance(v.cast<double>()), 0, 1e-4);
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d p = pose.translation + rng.NormalVector3(0.08);
      EXPECT_EQ(shape.SignedDistance(p) <= 0, shape.Contains(p));
    }
  }
  // Outside a cuboid's corner the distance is Euclidean.
  const Primitive box = Primitive::Cuboid({}, {2, 2, 2});
  EXPECT_NEAR(box.SignedDistance({2, 2, 1}), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(box.SignedDistance({0, 0, 0.5}), -0.5, 1e-12);
}

TEST(Primitive, VolumeAndTypeNames) {
  EXPECT_NEAR(Primitive::Cylinder({}, 0.1, 0.2).Volume(), M_PI * 0.002, 1e-12);
  EXPECT_EQ(ParsePrimitiveType(PrimitiveTypeName(Primitive::Type::kCylinder)),
            Primitive::Type::kCylinder);
  EXPECT_FALSE(ParsePrimitiveType("sphere"));
}

}  // namespace
}  // namespace mvf
