#include "mvf/grasp/grasp_simulation.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

// A 5 x 6 x 12 cm box standing on a table at z = 0.
SimulatedScene BoxScene() {
  SimulatedScene scene;
  SimulatedBody box;
  box.solid = Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                                        Eigen::Vector3d(0.1, 0.0, 0.06)),
                                {0.05, 0.06, 0.12});
  scene.bodies.push_back(box);
  return scene;
}

SceneModel ModelOf(const SimulatedScene& scene) {
  SceneModel model;
  model.table_plane = scene.table;
  for (const SimulatedBody& body : scene.bodies) model.primitives.push_back({*body.solid, 1.0, 1, ""});
  return model;
}

TEST(GraspSimulationTest, ThePlannersBestGraspLiftsTheBox) {
  const SimulatedScene scene = BoxScene();
  const GraspPlan plan = PlanGrasps(ModelOf(scene), {}, {}, Eigen::Vector3d::UnitZ(), GraspOptions{});
  ASSERT_FALSE(plan.objects[0].grasps.empty());
  EXPECT_EQ(SimulateGrasp(scene, 0, plan.objects[0].grasps[0], plan.gripper), GraspOutcome::kHeld);
}

TEST(GraspSimulationTest, TheBestGraspsOfACanLiftIt) {
  SimulatedScene scene;
  SimulatedBody can;
  can.solid = Primitive::Cylinder(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.05, 0.02, 0.075)), 0.03, 0.15);
  scene.bodies.push_back(can);
  GraspOptions options;
  const GraspPlan plan = PlanGrasps(ModelOf(scene), {}, {}, Eigen::Vector3d::UnitZ(), options);
  ASSERT_GE(plan.objects[0].grasps.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(SimulateGrasp(scene, 0, plan.objects[0].grasps[k], plan.gripper), GraspOutcome::kHeld) << k;
  }
}

TEST(GraspSimulationTest, AGraspBesideTheBoxDropsItAndOneThroughANeighbourCollides) {
  SimulatedScene scene = BoxScene();
  const GraspPlan plan = PlanGrasps(ModelOf(scene), {}, {}, Eigen::Vector3d::UnitZ(), GraspOptions{});
  ASSERT_FALSE(plan.objects[0].grasps.empty());
  // The same grasp 20 cm along the gripper's x: the fingers close on air.
  Grasp beside = plan.objects[0].grasps[0];
  const Eigen::Vector3d x = beside.world_from_gripper.rotation * Eigen::Vector3d::UnitX();
  for (Rigid3d* pose : {&beside.world_from_gripper, &beside.world_from_pre_grasp, &beside.world_from_retreat}) {
    pose->translation += 0.2 * x;
  }
  EXPECT_EQ(SimulateGrasp(scene, 0, beside, plan.gripper), GraspOutcome::kDropped);
  // A second box where the gripper's palm passes on its way to the grasp.
  const Grasp& best = plan.objects[0].grasps[0];
  SimulatedBody blocker;
  const Eigen::Vector3d midway = 0.5 * (best.world_from_gripper.translation + best.world_from_pre_grasp.translation);
  blocker.solid = Primitive::Cuboid(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(midway.x(), midway.y(), 0.15)),
                                    {0.03, 0.03, 0.3});
  scene.bodies.push_back(blocker);
  EXPECT_EQ(SimulateGrasp(scene, 0, best, plan.gripper), GraspOutcome::kCollision);
}

}  // namespace
}  // namespace mvf
