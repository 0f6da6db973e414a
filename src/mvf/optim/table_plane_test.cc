#include "mvf/optim/table_plane.h"

#include <gtest/gtest.h>

#include "mvf/synth/primitive_scene.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

PrimitiveScene TwoBoxes() {
  PrimitiveScene scene;
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.05, 0, 0.75 + 0.05}), {0.08, 0.06, 0.1}));
  scene.objects.push_back(Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.1, 0.05, 0.75 + 0.06}), 0.04, 0.12));
  return scene;
}

std::vector<Rigid3d> Cameras(const PrimitiveScene& scene) { return CirclePoses(scene, 12, 0.4, 0.4); }

// A camera at `centre` looking straight down.
Rigid3d LookingDown(const Eigen::Vector3d& centre) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), centre);
}

TEST(TablePlane, RecoversNoisyTableWithin2mm) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = TwoBoxes();
  const PointCloud cloud = SampleScene(scene, 0.004, 0.001, rng);
  const std::optional<TablePlane> table = EstimateTablePlane(cloud, Cameras(scene), {});
  ASSERT_TRUE(table);
  EXPECT_GT(table->normal().z(), std::cos(0.5 * M_PI / 180));  // oriented up, within 0.5 deg
  for (const Eigen::Vector3d& corner : {Eigen::Vector3d(-0.4, -0.4, 0.75), Eigen::Vector3d(0.4, 0.4, 0.75)}) {
    EXPECT_LT(std::abs(table->Height(corner)), 0.002);
  }
  EXPECT_TRUE(table->OverTable({0.3, -0.3, 0.9}, 0));
  EXPECT_FALSE(table->OverTable({0.5, 0, 0.75}, 0.05));
}

// A kitchen: a counter top at the table's height 1 m beyond its edge, and a wall crossing that
// height. The table's top is the part the cameras look at, not the hull of every inlier.
TEST(TablePlane, TopIsThePartTheCamerasLookAt) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = TwoBoxes();
  PointCloud cloud = SampleScene(scene, 0.004, 0.001, rng);
  for (double x = 1.4; x <= 2.0; x += 0.004) {
    for (double y = -0.8; y <= 0.8; y += 0.004) cloud.points.emplace_back(float(x), float(y), 0.75f);
  }
  for (double x = -2.0; x <= 2.0; x += 0.004) {
    for (double z = 0.0; z <= 2.0; z += 0.004) cloud.points.emplace_back(float(x), -2.0f, float(z));
  }
  const std::optional<TablePlane> table = EstimateTablePlane(cloud, Cameras(scene), {});
  ASSERT_TRUE(table);
  EXPECT_GT(table->normal().z(), 0.999);
  EXPECT_TRUE(table->OverTable({0.3, -0.3, 0.9}, 0));
  EXPECT_FALSE(table->OverTable({1.7, 0, 0.75}, 0.05));   // the counter
  EXPECT_FALSE(table->OverTable({0, -1.9, 0.75}, 0.05));  // before the wall
  EXPECT_FALSE(table->OverTable({0.5, 0, 0.75}, 0.05));
}

TEST(TablePlane, SkipsALargerPlaneWithCamerasOnBothSides) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = TwoBoxes();
  PointCloud cloud = SampleScene(scene, 0.004, 0.001, rng);
  // A wall through the camera circle, bigger than the table.
  for (double y = -0.8; y <= 0.8; y += 0.003) {
    for (double z = 0.0; z <= 1.6; z += 0.003) cloud.points.emplace_back(0.0f, float(y), float(z) + 0.3f);
  }
  const std::optional<TablePlane> table = EstimateTablePlane(cloud, Cameras(scene), {});
  ASSERT_TRUE(table);
  EXPECT_GT(table->normal().z(), 0.999);
  EXPECT_LT(std::abs(table->Height({0, 0, 0.75})), 0.002);
}

// Sparse points as a textured scene gives them: many on one end of the table and on the tops of
// flat boxes 3 cm tall at the other end, few on the table between. A plane tilted 3.4 deg through
// both holds more of them (1800) than the table (1100): RANSAC run long enough finds it. The
// table it leaves under it gives the table back.
TEST(TablePlane, APlaneThroughTheTableAndBoxTopsIsLoweredToTheTable) {
  Rng rng(testing::TestSeed());
  PointCloud cloud;
  auto add = [&](int count, double x0, double x1, double z) {
    for (int i = 0; i < count; ++i) {
      cloud.points.emplace_back(static_cast<float>(rng.Uniform(x0, x1)), static_cast<float>(rng.Uniform(-0.2, 0.2)),
                                static_cast<float>(0.75 + z + rng.Normal(0, 0.0005)));
    }
  };
  add(800, -0.3, -0.2, 0);     // the table's textured end
  add(300, -0.2, 0.2, 0);      // the table between
  add(1000, 0.2, 0.3, 0.03);   // box tops
  const std::vector<Rigid3d> centres = {LookingDown({0, -0.4, 1.3}), LookingDown({0.3, 0, 1.3}),
                                       LookingDown({0, 0.4, 1.3}), LookingDown({-0.3, 0, 1.3})};
  TablePlaneOptions options;
  options.ransac.min_iterations = 3000;
  options.ransac.max_iterations = 3000;
  TablePlaneOptions no_lowering = options;
  no_lowering.max_support_rounds = 0;
  const std::optional<TablePlane> tilted = EstimateTablePlane(cloud, centres, no_lowering);
  ASSERT_TRUE(tilted);
  EXPECT_LT(tilted->normal().z(), std::cos(2 * M_PI / 180));  // the trap is real
  const std::optional<TablePlane> table = EstimateTablePlane(cloud, centres, options);
  ASSERT_TRUE(table);
  EXPECT_GT(table->normal().z(), std::cos(0.2 * M_PI / 180));
  EXPECT_LT(std::abs(table->Height({0, 0, 0.75})), 0.001);
}

TEST(TablePlane, NoPlaneInABlob) {
  Rng rng(testing::TestSeed());
  PointCloud cloud;
  for (int i = 0; i < 3000; ++i) cloud.points.push_back(rng.NormalVector3(0.1).cast<float>());
  EXPECT_FALSE(EstimateTablePlane(cloud, {LookingDown({0, 0, 1})}, {}));
}

// A room as a kitchen recording sees it: the floor and a wall hold far more points than the table
// (the floor 3.6x, the wall 2.4x), and the cameras are on one side of each. The table is the
// plane the cameras look at: their optical axes meet it first.
TEST(TablePlane, FindsTheTableTheCamerasLookAtAmongFloorAndWalls) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = TwoBoxes();
  PointCloud cloud = SampleScene(scene, 0.01, 0.001, rng);
  const std::size_t table_points = cloud.size();
  auto add = [&](int count, auto point) {
    for (int i = 0; i < count; ++i) cloud.points.push_back(point().template cast<float>());
  };
  // The floor around the table (not under it), and a wall 1.5 m away.
  add(static_cast<int>(3.6 * table_points), [&] {
    Eigen::Vector3d p(rng.Uniform(-2.0, 2.0), rng.Uniform(-2.0, 2.0), rng.Normal(0, 0.001));
    while (std::abs(p.x()) < 0.45 && std::abs(p.y()) < 0.45) p.head<2>() = Eigen::Vector2d(rng.Uniform(-2.0, 2.0), rng.Uniform(-2.0, 2.0));
    return p;
  });
  add(static_cast<int>(2.4 * table_points),
      [&] { return Eigen::Vector3d(1.5 + rng.Normal(0, 0.001), rng.Uniform(-2.0, 2.0), rng.Uniform(0.0, 2.0)); });
  TablePlaneOptions first_only;
  first_only.max_planes = 1;
  const std::optional<TablePlane> largest = EstimateTablePlane(cloud, Cameras(scene), first_only);
  ASSERT_TRUE(largest);
  EXPECT_LT(std::abs(largest->Height({0, 0, 0})), 0.002);  // the trap is real: the floor
  const std::optional<TablePlane> table = EstimateTablePlane(cloud, Cameras(scene), {});
  ASSERT_TRUE(table);
  EXPECT_GT(table->normal().z(), std::cos(0.5 * M_PI / 180));
  EXPECT_LT(std::abs(table->Height({0, 0, 0.75})), 0.002);
}

// A plane tilted 35 deg under the cameras (a ramp, a cabinet's face seen from above): the table
// without gravity, no table with it; level to a gravity tilted as much, the table again.
TEST(TablePlane, WhereGravityIsKnownATiltedPlaneIsNoTable) {
  Rng rng(testing::TestSeed());
  const Eigen::AngleAxisd tilt(35 * M_PI / 180, Eigen::Vector3d::UnitX());
  PointCloud cloud;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p = tilt * Eigen::Vector3d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), rng.Normal(0, 0.001));
    cloud.points.push_back((p + Eigen::Vector3d(0, 0, 0.75)).cast<float>());
  }
  const std::vector<Rigid3d> cameras = Cameras(TwoBoxes());
  const std::optional<TablePlane> without = EstimateTablePlane(cloud, cameras, {});
  ASSERT_TRUE(without);
  EXPECT_NEAR(std::acos(without->normal().z()) * 180 / M_PI, 35, 0.5);
  EXPECT_FALSE(EstimateTablePlane(cloud, cameras, {}, Eigen::Vector3d(0, 0, -1)));
  const std::optional<TablePlane> level = EstimateTablePlane(cloud, cameras, {}, tilt * Eigen::Vector3d(0, 0, -1));
  ASSERT_TRUE(level);
  EXPECT_GT(level->normal().dot(tilt * Eigen::Vector3d::UnitZ()), std::cos(0.5 * M_PI / 180));
}

}  // namespace
}  // namespace mvf
