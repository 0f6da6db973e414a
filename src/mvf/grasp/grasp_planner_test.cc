#include "mvf/grasp/grasp_planner.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mvf/grasp/grasps_json.h"
#include "mvf/io/atomic_file.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A table at z = 0 with its normal up.
SceneModel TableScene() {
  SceneModel model;
  model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  return model;
}

ScenePrimitive Standing(const Eigen::Vector3d& size, const Eigen::Vector2d& xy, double yaw = 0) {
  ScenePrimitive p;
  p.shape = Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                                      Eigen::Vector3d(xy.x(), xy.y(), 0.5 * size.z())),
                              size);
  return p;
}

GraspPlan Plan(const SceneModel& model, const std::vector<ObjectModel>& models = {},
               const std::vector<Eigen::Vector3d>& unexplained = {}) {
  return PlanGrasps(model, models, {unexplained, {}}, Eigen::Vector3d::UnitZ(), GraspOptions{});
}

Eigen::Vector3d Axis(const Rigid3d& pose, int axis) { return pose.rotation * Eigen::Vector3d::Unit(axis); }

// The lowest point of the gripper's boxes (swept back to the pre-grasp pose) above the table.
double LowestPoint(const Grasp& grasp, const GripperOptions& gripper) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Rigid3d& pose : {grasp.world_from_gripper, grasp.world_from_pre_grasp}) {
    for (const GripperBox& box : GripperBoxes(gripper, grasp.opening)) {
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d sign((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1, (corner & 4) ? 1 : -1);
        lowest = std::min(lowest, (pose * (box.centre + 0.5 * sign.cwiseProduct(box.size))).z());
      }
    }
  }
  return lowest;
}

TEST(GraspPlannerTest, BoxOnATableIsGraspedAcrossItsFacesNeverFromBelow) {
  SceneModel model = TableScene();
  model.primitives.push_back(Standing({0.05, 0.06, 0.12}, {0.3, 0.1}, 0.4));
  const GraspPlan plan = Plan(model);
  ASSERT_EQ(plan.objects.size(), 1u);
  const ObjectGrasps& box = plan.objects[0];
  EXPECT_EQ(box.object, "primitive_000");
  EXPECT_EQ(box.kind, "primitive");
  ASSERT_EQ(box.grasps.size(), 10u);
  const GripperOptions gripper;
  for (const Grasp& grasp : box.grasps) {
    EXPECT_LE(Axis(grasp.world_from_gripper, 2).z(), 1e-6);  // never from under the table
    EXPECT_GE(LowestPoint(grasp, gripper), -1e-9);           // nothing of the gripper in the table
    EXPECT_NEAR(grasp.antipodality, 1.0, 1e-6);              // parallel faces
    // Across the 5 cm or the 6 cm faces: the 12 cm height does not fit.
    const double across = std::abs(Axis(grasp.world_from_gripper, 1).z()) > 0.9 ? 0.12 : 0.0;
    EXPECT_EQ(across, 0.0);
    EXPECT_TRUE(std::abs(grasp.width - 0.05) < 1e-4 || std::abs(grasp.width - 0.06) < 1e-4) << grasp.width;
    EXPECT_NEAR(grasp.opening, grasp.width + 0.02, 1e-6);  // the rays are cast in floats
    EXPECT_NEAR((grasp.world_from_pre_grasp.translation - grasp.world_from_gripper.translation).norm(), 0.1, 1e-9);
    EXPECT_NEAR(grasp.world_from_retreat.translation.z() - grasp.world_from_gripper.translation.z(), 0.1, 1e-9);
  }
  // The best grasp has its pads on the faces (but for their row nearest the palm, which keeps 1 cm
  // above the top), the closing line through the centre, and holds at every drawn pose (3 mm, 2
  // deg against 1 cm of clearance).
  const Grasp& best = box.grasps.front();
  EXPECT_NEAR(best.contact, 0.8, 1e-9);
  EXPECT_LT(best.centre_distance_m, 0.03);
  EXPECT_NEAR(best.robustness, 1.0, 1e-9);
  EXPECT_GT(best.quality, 0.5);
  for (std::size_t i = 1; i < box.grasps.size(); ++i) EXPECT_LE(box.grasps[i].score(), box.grasps[i - 1].score());
}

TEST(GraspPlannerTest, WhatDoesNotFitBetweenTheFingersGetsNoGrasp) {
  SceneModel model = TableScene();
  // 10 x 10 cm across, 5 cm tall: only a side approach closing vertically would fit, and its lower
  // finger would be in the table.
  model.primitives.push_back(Standing({0.10, 0.10, 0.05}, {0.0, 0.0}));
  const GraspPlan plan = Plan(model);
  ASSERT_EQ(plan.objects.size(), 1u);
  EXPECT_GT(plan.objects[0].closing, 0);
  EXPECT_EQ(plan.objects[0].collision_free, 0);
  EXPECT_TRUE(plan.objects[0].grasps.empty());
}

TEST(GraspPlannerTest, AGraspThatWouldHitANeighbourIsNotWritten) {
  SceneModel model = TableScene();
  model.primitives.push_back(Standing({0.05, 0.05, 0.12}, {0.0, 0.0}));
  const GraspPlan alone = Plan(model);
  // A taller box 1 cm beside it along x: no finger fits into the gap (1.2 cm thick + 1 cm clearance).
  model.primitives.push_back(Standing({0.05, 0.05, 0.2}, {0.06, 0.0}));
  const GraspPlan crowded = Plan(model);
  ASSERT_EQ(crowded.objects.size(), 2u);
  const ObjectGrasps& box = crowded.objects[0];
  EXPECT_LT(box.collision_free, alone.objects[0].collision_free);
  ASSERT_FALSE(box.grasps.empty());
  for (const Grasp& grasp : box.grasps) {
    EXPECT_LT(std::abs(Axis(grasp.world_from_gripper, 1).x()), 0.1) << "a finger in the 1 cm gap";
    // The palm and fingers stay out of the neighbour: its near face is at x = 0.035.
    for (const Rigid3d& pose : {grasp.world_from_gripper, grasp.world_from_pre_grasp}) {
      for (const GripperBox& b : GripperBoxes(GripperOptions{}, grasp.opening)) {
        for (int corner = 0; corner < 8; ++corner) {
          const Eigen::Vector3d sign((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1, (corner & 4) ? 1 : -1);
          const Eigen::Vector3d p = pose * (b.centre + 0.5 * sign.cwiseProduct(b.size));
          EXPECT_FALSE(p.x() > 0.035 && p.z() < 0.2 && std::abs(p.y()) < 0.025) << p.transpose();
        }
      }
    }
  }
}

TEST(GraspPlannerTest, CylinderGraspsAreDistinctUpToItsSymmetry) {
  SceneModel model = TableScene();
  ScenePrimitive can;
  can.shape = Primitive::Cylinder(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.06)), 0.03, 0.12);
  model.primitives.push_back(can);
  GraspOptions options;
  options.evaluated_grasps = 100;
  options.max_grasps = 100;
  const GraspPlan plan = PlanGrasps(model, {}, {}, Eigen::Vector3d::UnitZ(), options);
  const ObjectGrasps& grasps = plan.objects[0];
  ASSERT_FALSE(grasps.grasps.empty());
  int side = 0, top = 0;
  for (const Grasp& grasp : grasps.grasps) {
    EXPECT_NEAR(grasp.width, 0.06, 2e-3);  // across the diameter (the 12 cm height does not fit)
    const double down = -Axis(grasp.world_from_gripper, 2).z();
    if (std::abs(down) < 1e-6) ++side;
    if (down > 0.999) ++top;
  }
  // Side grasps at the middle, half-way and near the ends (the turns about the axis are one grasp,
  // and so are the heights above and below the middle: the cylinder's half turn about x), from the
  // top at two depths (the whole pads but the palm's 1 cm, and half of them); from the bottom they
  // would be in the table.
  EXPECT_EQ(side, 3);
  EXPECT_EQ(top, 2);
  // Nothing else is on the table: what is not free has a finger in it (side grasps at the lowest height).
  EXPECT_GT(grasps.blocked_by_table, 0);
  EXPECT_EQ(grasps.collision_free + grasps.blocked_by_table, grasps.closing);
}

TEST(GraspPlannerTest, KnownObjectMeshesGiveAntipodalGrasps) {
  SceneModel model = TableScene();
  SceneObject object;
  object.name = "Box";
  object.world_from_object = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                                     Eigen::Vector3d(0.1, 0.2, 0.05));
  model.objects = {object, object};
  model.objects[1].world_from_object.translation.x() += 0.3;
  const std::vector<ObjectModel> models = {MakeObjectModel("Box", MakeBoxMesh({0.04, 0.07, 0.1}), Symmetry::kNone)};
  const GraspPlan plan = Plan(model, models);
  ASSERT_EQ(plan.objects.size(), 2u);
  EXPECT_EQ(plan.objects[0].object, "Box");
  EXPECT_EQ(plan.objects[1].object, "Box_2");
  EXPECT_EQ(plan.objects[1].kind, "known_object");
  EXPECT_EQ(plan.objects[1].index, 1);
  for (const ObjectGrasps& grasps : plan.objects) {
    ASSERT_FALSE(grasps.grasps.empty());
    const Grasp& best = grasps.grasps.front();
    EXPECT_GT(best.antipodality, 0.99);
    EXPECT_TRUE(std::abs(best.width - 0.04) < 1e-3 || std::abs(best.width - 0.07) < 1e-3) << best.width;
    EXPECT_GT(best.robustness, 0.8);
    // Across 7 cm the 8 cm opening leaves 5 mm a side (against 1 cm across 4 cm): less robust.
    double robust[2] = {0, 0};
    int count[2] = {0, 0};
    for (const Grasp& grasp : grasps.grasps) {
      const int wide = grasp.width > 0.05 ? 1 : 0;
      robust[wide] += grasp.robustness;
      ++count[wide];
    }
    ASSERT_GT(count[0], 0);
    ASSERT_GT(count[1], 0);
    EXPECT_GT(robust[0] / count[0], 0.9);
    EXPECT_LT(robust[1] / count[1], 0.95);
    for (const Grasp& grasp : grasps.grasps) EXPECT_GE(LowestPoint(grasp, GripperOptions{}), -1e-9);
  }
}

TEST(GraspPlannerTest, ACanIsGraspedFromTheTopAndTheSide) {
  SceneModel model = TableScene();
  SceneObject can;
  can.name = "Can";
  can.world_from_object = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.05));
  model.objects = {can};
  const std::vector<ObjectModel> models = {MakeObjectModel("Can", MakeCylinderMesh(0.03, 0.1, 48), Symmetry::kCylindrical)};
  GraspOptions options;
  options.evaluated_grasps = 100;
  options.max_grasps = 100;
  const GraspPlan plan = PlanGrasps(model, models, {}, Eigen::Vector3d::UnitZ(), options);
  int top = 0, side = 0;
  for (const Grasp& grasp : plan.objects[0].grasps) {
    const double down = -Axis(grasp.world_from_gripper, 2).z();
    top += down > 0.99;
    side += std::abs(down) < 0.1;
    // Across the diameter, or along a chord tilted within the friction cone (to the rims).
    EXPECT_GE(grasp.width, 0.06 - 1e-3);
    EXPECT_LE(grasp.width, 0.07);
  }
  EXPECT_GT(top, 0);
  EXPECT_GT(side, 0);
}

TEST(GraspPlannerTest, UnexplainedPointsBlockGraspsThroughThem) {
  SceneModel model = TableScene();
  model.primitives.push_back(Standing({0.05, 0.05, 0.12}, {0.0, 0.0}));
  // A wall of unexplained points 2 cm beside the box's +y face and on over its top.
  std::vector<Eigen::Vector3d> points;
  for (double x = -0.1; x <= 0.1; x += 0.002) {
    for (double z = 0.0; z <= 0.3; z += 0.002) points.emplace_back(x, 0.045, z);
  }
  const GraspPlan plan = Plan(model, {}, points);
  ASSERT_FALSE(plan.objects[0].grasps.empty());
  for (const Grasp& grasp : plan.objects[0].grasps) {
    EXPECT_LT(std::abs(Axis(grasp.world_from_gripper, 1).y()), 0.1) << "a finger through the wall";
    EXPECT_GT(Axis(grasp.world_from_gripper, 2).y(), -0.9) << "an approach through the wall";
  }
  // One point to a cell is noise (a cell is occupied from 8 points on): it blocks nothing.
  const std::vector<Eigen::Vector3d> sparse = {{0.0, 0.045, 0.05}, {0.05, 0.045, 0.2}};
  EXPECT_EQ(Plan(model, {}, sparse).objects[0].collision_free, Plan(model).objects[0].collision_free);
}

// A fit that missed part of its object: the box reaches 1.4 cm beyond its solid's +x face. The
// object's top, seen in the cloud there (labelled with the solid within 1 cm, then its halo: not
// an obstacle of the cloud), keeps the fingers out where they would come down on it. (Only the
// top is in this cloud: the test of the contacts on the seen surface is off.)
TEST(GraspPlannerTest, ThePrimitivesSeenSurfaceBlocksFingersThatTheFitLetsThrough) {
  SceneModel model = TableScene();
  model.primitives.push_back(Standing({0.045, 0.05, 0.06}, {0.0, 0.0}));
  GraspCloud cloud;
  cloud.on_primitives.resize(1);
  for (double x = 0.0225; x <= 0.0365; x += 0.001) {
    for (double y = -0.025; y <= 0.025; y += 0.001) {
      (x < 0.0325 ? cloud.on_primitives[0] : cloud.unexplained).emplace_back(x, y, 0.06);
    }
  }
  const GraspPlan fit_only = Plan(model);
  GraspOptions options;
  options.seen_contact_radius_m = 0;
  const GraspPlan seen = PlanGrasps(model, {}, cloud, Eigen::Vector3d::UnitZ(), options);
  const auto across_x_from_above = [](const GraspPlan& plan) {
    return std::count_if(plan.objects[0].grasps.begin(), plan.objects[0].grasps.end(), [](const Grasp& g) {
      return std::abs(Axis(g.world_from_gripper, 1).x()) > 0.9 && Axis(g.world_from_gripper, 2).z() < -0.9;
    });
  };
  EXPECT_GT(across_x_from_above(fit_only), 0);  // the 4.5 cm solid taken from above across x
  EXPECT_EQ(across_x_from_above(seen), 0);      // a finger would come down on the seen top
  EXPECT_GT(seen.objects[0].blocked_by_itself, fit_only.objects[0].blocked_by_itself);
  EXPECT_EQ(seen.objects[0].blocked_by_cloud, 0);
  ASSERT_FALSE(seen.objects[0].grasps.empty());  // across y, clear of the seen top, it still goes
}

// A lying cylinder fitted at half its length (the cameras saw 5 of its 10 cm, and the end of that
// half): a grasp across its length would close one finger on the unseen cut; across the diameter
// both fingers close on seen surface.
TEST(GraspPlannerTest, APrimitiveIsGraspedOnlyOnTheSurfaceItsCloudSaw) {
  SceneModel model = TableScene();
  ScenePrimitive lying;
  const double r = 0.019, half = 0.025;
  lying.shape = Primitive::Cylinder(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
                                           Eigen::Vector3d(0, 0, r)),
                                    r, 2 * half);
  model.primitives.push_back(lying);
  GraspCloud cloud;
  cloud.on_primitives.resize(1);
  for (double x = -half; x <= half; x += 0.002) {
    for (double angle = 0; angle <= M_PI; angle += 0.05) {
      cloud.on_primitives[0].emplace_back(x, r * std::cos(angle), r + r * std::sin(angle));  // its upper side
    }
  }
  for (double y = -r; y <= r; y += 0.002) {
    for (double z = 0.002; z <= 2 * r; z += 0.002) {
      if (y * y + (z - r) * (z - r) <= r * r) cloud.on_primitives[0].emplace_back(-half, y, z);  // the seen end
    }
  }
  const auto along = [](const GraspPlan& plan) {
    return std::count_if(plan.objects[0].grasps.begin(), plan.objects[0].grasps.end(),
                         [](const Grasp& g) { return std::abs(Axis(g.world_from_gripper, 1).x()) > 0.9; });
  };
  GraspOptions options;
  options.evaluated_grasps = 100;
  options.max_grasps = 100;
  const GraspPlan seen = PlanGrasps(model, {}, cloud, Eigen::Vector3d::UnitZ(), options);
  options.seen_contact_radius_m = 0;
  const GraspPlan fit_only = PlanGrasps(model, {}, cloud, Eigen::Vector3d::UnitZ(), options);
  EXPECT_GT(along(fit_only), 0);  // end to end, 5 cm
  EXPECT_EQ(along(seen), 0);
  ASSERT_FALSE(seen.objects[0].grasps.empty());
  for (const Grasp& grasp : seen.objects[0].grasps) EXPECT_NEAR(grasp.width, 2 * r, 2e-3);
  EXPECT_LT(seen.objects[0].closing, fit_only.objects[0].closing);
}

TEST(GraspPlannerTest, PlanRoundTripsThroughItsJson) {
  SceneModel model = TableScene();
  model.primitives.push_back(Standing({0.05, 0.06, 0.12}, {0.3, 0.1}, 0.4));
  const GraspPlan plan = Plan(model);
  const testing::ScopedTempDir dir;
  WriteGraspPlan(plan, dir.path() / "grasps.json");
  const GraspPlan read = ReadGraspPlan(dir.path() / "grasps.json");
  ASSERT_EQ(read.objects.size(), 1u);
  ASSERT_EQ(read.objects[0].grasps.size(), plan.objects[0].grasps.size());
  EXPECT_EQ(read.objects[0].collision_free, plan.objects[0].collision_free);
  EXPECT_NEAR(read.objects[0].grasps[3].score(), plan.objects[0].grasps[3].score(), 1e-12);
  EXPECT_LT((read.objects[0].grasps[3].world_from_gripper.translation - plan.objects[0].grasps[3].world_from_gripper.translation).norm(), 1e-9);
  EXPECT_EQ(read.gripper.max_opening_m, 0.08);

  WriteMoveItGrasps(plan, dir.path() / "moveit_grasps.json");
  const nlohmann::json moveit = nlohmann::json::parse(ReadFileToString(dir.path() / "moveit_grasps.json"));
  ASSERT_EQ(moveit.size(), 1u);
  EXPECT_EQ(moveit[0]["allowed_touch_objects"][0], "primitive_000");
  EXPECT_NEAR(moveit[0]["grasp_posture"]["points"][0]["positions"][0].get<double>(), 0.5 * plan.objects[0].grasps[0].width, 1e-12);
  EXPECT_NEAR(moveit[0]["grasp_pose"]["pose"]["position"]["x"].get<double>(),
              plan.objects[0].grasps[0].world_from_gripper.translation.x(), 1e-12);
}

}  // namespace
}  // namespace mvf
