#include "mvf/synth/layout.h"

#include <map>

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// The surface of a placed object in the world frame.
TriangleMesh WorldMesh(const PlacedObject& object, const TriangleMesh& known) {
  if (object.primitive && !object.mesh) return object.primitive->ToMesh(1024);
  TriangleMesh mesh = object.mesh ? *object.mesh : known;
  mesh.Transform(object.world_from_object);
  return mesh;
}

// Layouts of `options` with one known box: at least `min_objects` placed, every object resting
// on the table top, and no surface sample of one inside another's primitive (an independent 3D
// check of the footprint test used for placement; a real shape's primitive, its best fit, holds
// less than its surface, except the tapered can's, which holds less than its bottom).
void ExpectRestingApart(const LayoutOptions& options, std::size_t min_objects) {
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.16, 0.21, 0.07));
  for (int trial = 0; trial < 8; ++trial) {
    Rng rng(testing::TestSeed() + trial);
    const TabletopLayout layout = GenerateLayout(options, {&box}, rng);
    ASSERT_GE(layout.objects.size(), min_objects);
    std::vector<TriangleMesh> meshes;
    for (const PlacedObject& object : layout.objects) {
      TriangleMesh mesh = WorldMesh(object, box);
      // Resting: the lowest point touches the table top.
      EXPECT_NEAR(mesh.BoundingBox().min().z(), layout.table_height, 1e-6);
      // On the table.
      EXPECT_LT(mesh.BoundingBox().max().head<2>().cwiseAbs().maxCoeff(), 0.5 * layout.table_size.maxCoeff());
      meshes.push_back(std::move(mesh));
    }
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

class LayoutTest : public ::testing::TestWithParam<Clutter> {};

TEST_P(LayoutTest, ObjectsNeverInterpenetrateAndRestOnTheTable) {
  LayoutOptions options;
  options.clutter = GetParam();
  options.num_primitives = 12;
  ExpectRestingApart(options, 8);
  options.real_shape_fraction = 1;
  ExpectRestingApart(options, 8);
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

// Every kind of real shape, each with its best-fitting primitive as layout.h states: a bottle and a
// rounded box inside theirs (touching it), a tapered can's cylinder between its top and bottom
// radii with its volume, a leaning box tipped 8-20 deg.
TEST(GenerateLayout, RealShapesComeWithTheirBestFittingPrimitives) {
  LayoutOptions options;
  options.num_primitives = 12;
  options.real_shape_fraction = 1;
  std::map<UnknownShape, int> seen;
  for (int trial = 0; trial < 4; ++trial) {
    Rng rng(testing::TestSeed() + trial);
    for (const PlacedObject& object : GenerateLayout(options, {}, rng).objects) {
      ASSERT_TRUE(object.primitive);
      ++seen[object.shape];
      const Primitive& fit = *object.primitive;
      const TriangleMesh mesh = WorldMesh(object, TriangleMesh());
      double outside = -1;
      for (const Eigen::Vector3f& v : mesh.vertices) outside = std::max(outside, fit.SignedDistance(v.cast<double>()));
      switch (object.shape) {
        case UnknownShape::kBottle:
        case UnknownShape::kRoundedBox:
          EXPECT_EQ(fit.type, object.shape == UnknownShape::kBottle ? Primitive::Type::kCylinder : Primitive::Type::kCuboid);
          EXPECT_NEAR(outside, 0.0, 1e-6);
          break;
        case UnknownShape::kTaperedCan: {
          EXPECT_EQ(fit.type, Primitive::Type::kCylinder);
          double bottom = 0, top = 0;
          for (const Eigen::Vector3f& v : mesh.vertices) {
            const Eigen::Vector3d p = fit.world_from_shape.Inverse() * v.cast<double>();
            double& radius = p.z() < 0 ? bottom : top;
            radius = std::max(radius, p.head<2>().norm());
          }
          EXPECT_LT(top, 0.91 * bottom);
          EXPECT_NEAR(fit.radius() * fit.radius(), (bottom * bottom + bottom * top + top * top) / 3, 1e-5 * bottom * bottom);  // float vertices
          EXPECT_GT(outside, 0.001);  // its bottom's rim, outside
          break;
        }
        case UnknownShape::kLeaningBox: {
          ASSERT_FALSE(object.mesh);
          double upright = 180;
          for (int k = 0; k < 3; ++k) {
            const double cosine = std::abs(fit.world_from_shape.RotationMatrix().col(k).z());
            upright = std::min(upright, std::acos(std::min(1.0, cosine)) * 180 / M_PI);
          }
          EXPECT_GE(upright, 8 - 1e-9);
          EXPECT_LE(upright, 20 + 1e-9);
          break;
        }
        case UnknownShape::kPrimitive: ADD_FAILURE() << "a perfect primitive"; break;
      }
    }
  }
  for (const UnknownShape shape : {UnknownShape::kBottle, UnknownShape::kRoundedBox, UnknownShape::kTaperedCan, UnknownShape::kLeaningBox}) {
    EXPECT_GE(seen[shape], 3) << EnumName(shape);
  }
}

TEST(GenerateLayout, CabinetsStandAgainstTheWallsApartAndClearOfTheRoomWalk) {
  LayoutOptions options;
  options.num_cabinets = 8;
  std::size_t placed = 0;
  for (int trial = 0; trial < 8; ++trial) {
    Rng rng(testing::TestSeed() + trial);
    const TabletopLayout layout = GenerateLayout(options, {}, rng);
    placed += layout.cabinets.size();
    for (std::size_t a = 0; a < layout.cabinets.size(); ++a) {
      const Cabinet& cabinet = layout.cabinets[a];
      const Eigen::Vector3d low = cabinet.centre - 0.5 * cabinet.size, high = cabinet.centre + 0.5 * cabinet.size;
      EXPECT_NEAR(low.z(), 0, 1e-12);  // on the floor
      // 3 cm from one wall, inside the room.
      const Eigen::Vector2d gap = layout.room_half_size - high.head<2>().cwiseMax(-low.head<2>());
      EXPECT_NEAR(gap.minCoeff(), 0.03, 1e-9);
      EXPECT_GE(gap.maxCoeff(), 0);
      // At least 15 cm from the room walk's ellipse (0.45 m beyond the table's edges), measured
      // from the nearest face along the axis the cabinet stands on.
      const Eigen::Vector2d walk = 0.5 * layout.table_size + Eigen::Vector2d::Constant(0.45);
      const int axis = gap.x() < gap.y() ? 0 : 1;
      EXPECT_GE(std::min(std::abs(low[axis]), std::abs(high[axis])) - walk[axis], 0.15 - 1e-9);
      for (std::size_t b = 0; b < a; ++b) {
        const Cabinet& other = layout.cabinets[b];
        const Eigen::Vector2d apart = (cabinet.centre - other.centre).head<2>().cwiseAbs() -
                                      0.5 * (cabinet.size + other.size).head<2>();
        EXPECT_GT(apart.maxCoeff(), 0.02);
      }
    }
  }
  EXPECT_GE(placed, 40u);  // most of the 64 asked for find a place
}

TEST(GenerateLayout, NoCabinetsLeavesTheLayoutAsItWas) {
  LayoutOptions options;
  Rng a(testing::TestSeed()), b(testing::TestSeed());
  const TabletopLayout plain = GenerateLayout(options, {}, a);
  options.num_cabinets = 3;
  const TabletopLayout furnished = GenerateLayout(options, {}, b);
  ASSERT_EQ(plain.objects.size(), furnished.objects.size());
  for (std::size_t k = 0; k < plain.objects.size(); ++k) {
    EXPECT_EQ(plain.objects[k].world_from_object.translation, furnished.objects[k].world_from_object.translation);
  }
  EXPECT_TRUE(plain.cabinets.empty());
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
