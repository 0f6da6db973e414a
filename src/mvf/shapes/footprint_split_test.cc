#include "mvf/shapes/footprint_split.h"

#include <gtest/gtest.h>

#include "mvf/geometry/primitive.h"
#include "mvf/synth/primitive_scene.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

constexpr double kTableZ = 0.75;

TablePlane Table() {
  PrimitiveScene scene;
  scene.table_height = kTableZ;
  return SceneTable(scene);
}

Rigid3d Upright(double yaw, double x, double y, double height) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), {x, y, kTableZ + height / 2});
}

// The surface points of the solids (without their resting faces, as a camera above sees them),
// 1 mm noise; `owner` gets each point's solid.
std::vector<Eigen::Vector3d> Points(const std::vector<Primitive>& solids, std::vector<int>* owner) {
  Rng rng(testing::TestSeed());
  std::vector<Eigen::Vector3d> points;
  for (std::size_t k = 0; k < solids.size(); ++k) {
    for (const Eigen::Vector3f& p : SampleSurface(solids[k].ToMesh(), 0.003, rng).points) {
      if (p.z() < kTableZ + 1e-4) continue;
      points.push_back(p.cast<double>() + rng.NormalVector3(0.001));
      owner->push_back(static_cast<int>(k));
    }
  }
  return points;
}

// Share of the points whose part is their solid's, the parts numbered as the solids are matched
// by majority.
double Agreement(const std::vector<int>& part, const std::vector<int>& owner, int parts) {
  std::vector<std::vector<int>> votes(parts, std::vector<int>(parts, 0));
  for (std::size_t i = 0; i < part.size(); ++i) ++votes[owner[i]][part[i]];
  int agree = 0;
  for (const std::vector<int>& row : votes) agree += *std::max_element(row.begin(), row.end());
  return static_cast<double>(agree) / part.size();
}

// Two cans of the same height touching: one disc pair joined at a point from above, however the
// views merged them.
TEST(SplitFootprint, TwoTouchingCansAreSplitAtTheirNeck) {
  const std::vector<Primitive> cans = {Primitive::Cylinder(Upright(0, 0, 0, 0.1), 0.03, 0.1),
                                       Primitive::Cylinder(Upright(0, 0.061, 0.01, 0.1), 0.028, 0.1)};
  std::vector<int> owner;
  const std::vector<Eigen::Vector3d> points = Points(cans, &owner);
  int parts = 0;
  bool by_notch = true;
  const std::vector<int> part = SplitFootprint(points, Table(), {}, &parts, &by_notch);
  ASSERT_EQ(parts, 2);
  EXPECT_FALSE(by_notch);
  EXPECT_GT(Agreement(part, owner, 2), 0.98);
}

// A box and a smaller one turned by 35 degrees whose corner touches the first's side.
TEST(SplitFootprint, BoxesAtDifferentYawsAreSplitWhereTheyTouch) {
  const double yaw = 0.6, w = 0.10, d = 0.06;
  const double reach = (w * std::cos(yaw) + d * std::sin(yaw)) / 2;
  const std::vector<Primitive> boxes = {Primitive::Cuboid(Upright(0, 0, 0, 0.03), {0.12, 0.08, 0.03}),
                                        Primitive::Cuboid(Upright(yaw, 0.06 + reach + 0.001, 0.01, 0.03), {w, d, 0.03})};
  std::vector<int> owner;
  const std::vector<Eigen::Vector3d> points = Points(boxes, &owner);
  int parts = 0;
  const std::vector<int> part = SplitFootprint(points, Table(), {}, &parts);
  ASSERT_EQ(parts, 2);
  EXPECT_GT(Agreement(part, owner, 2), 0.95);
}

// A box whose end abuts a can: the box's ridge rises into the disc's with no neck between them,
// but the outline has a notch on either side of the contact.
TEST(SplitFootprint, ABoxEndOnAgainstACanIsCutBetweenTheNotches) {
  const double radius = 0.0415, length = 0.115;
  const std::vector<Primitive> solids = {
      Primitive::Cylinder(Upright(0, 0, 0, 0.1), radius, 0.1),
      Primitive::Cuboid(Upright(0, radius + 0.001 + length / 2, 0.005, 0.07), {length, 0.045, 0.07})};
  std::vector<int> owner;
  const std::vector<Eigen::Vector3d> points = Points(solids, &owner);
  FootprintSplitOptions without_cut;
  without_cut.min_notch_m = 0;
  int parts = 0;
  SplitFootprint(points, Table(), without_cut, &parts);
  EXPECT_EQ(parts, 1);  // no neck
  bool by_notch = false;
  const std::vector<int> part = SplitFootprint(points, Table(), {}, &parts, &by_notch);
  ASSERT_EQ(parts, 2);
  EXPECT_TRUE(by_notch);
  // The cut runs between the notches, 8 mm inside the box's end (where its sides meet the
  // disc): that sliver goes to the can until the parts take the points nearest their solids
  // (primitive_shapes.cc).
  EXPECT_GT(Agreement(part, owner, 2), 0.93);
}

// One solid has one part, whatever its footprint's shape: a long thin box (its distance's ridge
// is a line), a can, a lying cylinder, a cube.
TEST(SplitFootprint, OneSolidIsOnePart) {
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  for (const Primitive& solid : {Primitive::Cuboid(Upright(0.4, 0, 0, 0.05), {0.25, 0.05, 0.05}),
                                 Primitive::Cylinder(Upright(0, 0, 0, 0.12), 0.04, 0.12),
                                 Primitive::Cylinder(Rigid3d(lying, {0, 0, kTableZ + 0.03}), 0.03, 0.2),
                                 Primitive::Cuboid(Upright(0.2, 0, 0, 0.07), {0.07, 0.07, 0.07})}) {
    std::vector<int> owner;
    int parts = 0;
    SplitFootprint(Points({solid}, &owner), Table(), {}, &parts);
    EXPECT_EQ(parts, 1);
  }
}

// Two patches 1 mm apart: one texture running across the border steps about as much as within
// each patch; two textures of different base colours step several times more.
TEST(ColourStep, IsAboutOneForOneTextureAndHigherForTwo) {
  Rng rng(testing::TestSeed());
  std::vector<Eigen::Vector3d> left, right;
  std::vector<Eigen::Vector3f> left_colors, right_same, right_other;
  auto texture = [&](double x, double y) -> Eigen::Vector3f {
    return Eigen::Vector3f(0.5f + 0.2f * static_cast<float>(std::sin(300 * x + 100 * y)),
                           0.4f + 0.1f * static_cast<float>(std::cos(250 * y)), 0.3f) +
           rng.NormalVector3(0.03).cast<float>();
  };
  for (double y = -0.03; y <= 0.03; y += 0.002) {
    for (double x = -0.05; x < 0; x += 0.002) {
      left.emplace_back(x, y, 0);
      left_colors.push_back(texture(x, y));
    }
    for (double x = 0.001; x <= 0.05; x += 0.002) {
      right.emplace_back(x, y, 0);
      right_same.push_back(texture(x, y));
      right_other.push_back(texture(x, y) + Eigen::Vector3f(-0.3f, 0.3f, 0.4f));
    }
  }
  const double same = ColourStep(left, left_colors, right, right_same);
  const double other = ColourStep(left, left_colors, right, right_other);
  EXPECT_GT(same, 0.7);
  EXPECT_LT(same, 1.4);
  EXPECT_GT(other, 3.0);
  EXPECT_EQ(ColourStep(left, {}, right, right_same), 0.0);
}

}  // namespace
}  // namespace mvf
