#include "mvf/synth/layout.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

class LayoutTest : public ::testing::TestWithParam<Clutter> {};

TEST_P(LayoutTest, ObjectsNeverInterpenetrateAndRestOnTheTable) {
  LayoutOptions options;
  options.clutter = GetParam();
  options.num_primitives = 12;
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.16, 0.21, 0.07));
  for (int trial = 0; trial < 8; ++trial) {
    Rng rng(testing::TestSeed() + trial);
    const TabletopLayout layout = GenerateLayout(options, {&box}, rng);
    ASSERT_GE(layout.objects.size(), 8u);
    std::vector<TriangleMesh> meshes;
    for (const PlacedObject& object : layout.objects) {
      TriangleMesh mesh = object.primitive ? object.primitive->ToMesh(1024) : box;
      if (!object.primitive) mesh.Transform(object.world_from_object);
      // Resting: the lowest point touches the table top.
      EXPECT_NEAR(mesh.BoundingBox().min().z(), layout.table_height, 1e-6);
      // On the table.
      EXPECT_LT(mesh.BoundingBox().max().head<2>().cwiseAbs().maxCoeff(), 0.5 * layout.table_size.maxCoeff());
      meshes.push_back(std::move(mesh));
    }
    // No surface sample of one primitive lies inside another (an independent 3D check of the
    // footprint test used for placement).
    Rng sample_rng(1);
    for (std::size_t a = 0; a < layout.objects.size(); ++a) {
      const SurfaceSamples samples = SampleSurface(meshes[a], 0.01, sample_rng);
      for (std::size_t b = 0; b < layout.objects.size(); ++b) {
        if (a == b || !layout.objects[b].primitive) continue;
        Primitive shrunk = *layout.objects[b].primitive;
        shrunk.size -= Eigen::Vector3d::Constant(2e-4);
        for (const Eigen::Vector3f& p : samples.points) {
          ASSERT_FALSE(shrunk.Contains(p.cast<double>())) << "object " << a << " enters object " << b;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllClutterLevels, LayoutTest,
                         ::testing::Values(Clutter::kSparse, Clutter::kDefault, Clutter::kTouching),
                         [](const auto& info) { return EnumName(info.param); });

TEST(GenerateLayout, TouchingLevelPutsObjectsAgainstEachOther) {
  LayoutOptions options;
  options.clutter = Clutter::kTouching;
  options.num_primitives = 10;
  Rng rng(testing::TestSeed());
  const TabletopLayout layout = GenerateLayout(options, {}, rng);
  int touching = 0;
  for (std::size_t a = 0; a < layout.objects.size(); ++a) {
    double nearest = 1e9;
    for (std::size_t b = 0; b < layout.objects.size(); ++b) {
      if (a != b) nearest = std::min(nearest, SeparatingDistance(layout.objects[a].footprint, layout.objects[b].footprint));
    }
    EXPECT_GE(nearest, 0.0);
    touching += nearest < 0.005;
  }
  EXPECT_GE(touching, static_cast<int>(layout.objects.size()) - 1);
}

TEST(GenerateLayout, BesidePutsTheSecondCopyNextToTheFirst) {
  LayoutOptions options;
  options.num_primitives = 6;
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.1, 0.14, 0.05));
  for (int trial = 0; trial < 8; ++trial) {
    Rng rng(testing::TestSeed() + trial);
    const TabletopLayout layout = GenerateLayout(options, {&box, &box}, rng, {-1, 0});
    ASSERT_EQ(layout.objects[1].known_index, 1);
    const double gap = SeparatingDistance(layout.objects[0].footprint, layout.objects[1].footprint);
    EXPECT_GE(gap, 0.0);
    EXPECT_LE(gap, 0.0101);  // the default clutter's gaps are 1.5-5 cm
  }
}

TEST(SeparatingDistance, MatchesGapOfAlignedSquares) {
  const std::vector<Eigen::Vector2d> a = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Eigen::Vector2d> b = {{1.25, 0.5}, {2.25, 0.5}, {2.25, 1.5}, {1.25, 1.5}};
  EXPECT_NEAR(SeparatingDistance(a, b), 0.25, 1e-12);
  const std::vector<Eigen::Vector2d> c = {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
  EXPECT_LT(SeparatingDistance(a, c), 0.0);
}

}  // namespace
}  // namespace mvf
