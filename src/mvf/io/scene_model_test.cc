#include "mvf/io/scene_model.h"

#include <gtest/gtest.h>

#include "mvf/io/groundtruth.h"
#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(SceneModel, RoundTripKeepsEveryField) {
  Rng rng(testing::TestSeed());
  SceneModel model;
  for (int i = 0; i < 3; ++i) {
    model.frames.push_back({"images/" + std::to_string(i) + ".png",
                            Rigid3d::FromRotationVector(rng.NormalVector3(1), rng.NormalVector3(1)), std::nullopt, "", {}});
  }
  model.point_cloud = "point_cloud.ply";
  model.table_plane = Eigen::Vector4d(0, 0, 1, -0.75);
  model.primitives.push_back({Primitive::Cylinder(model.frames[0].world_from_camera, 0.03, 0.1), 0.9, 12, "primitives/000.ply"});
  model.primitives.push_back({Primitive::Cuboid({}, {0.1, 0.2, 0.3}), 0.8, 5, ""});
  model.objects.push_back({"Ketchup", model.frames[1].world_from_camera, 0.7, 9, "shape"});
  model.levels = {1, 3};
  model.stages = {"pose_refinement"};
  model.sparse_points = "sparse_points.ply";
  model.camera_mask = "camera_mask.png";
  model.kinematic_camera_from_camera = Rigid3d({1, 0, 0, 0}, {0.001, 0.002, 0.003});
  model.frames[1].depth_range = std::pair(0.3, 0.9);
  model.frames[2].depth_map = "depth/000002.png";
  model.timings_s["level1"] = 1.5;
  model.frames[1].registration = {false, false, "the same image as frame 0", std::nullopt, "", std::nullopt};
  model.frames[2].registration = {true, true, "replaced by a resection", FrameRegistration::Correction{2.5, 0.1, 4.0},
                                  "a correction of 4 sigmas", PoseAccuracy{0.2, 0.004}};
  model.frames[0].registration.keyframe = false;
  model.frames[0].registration.note = "tracked from keyframes 1 and 2 on 40 points, RMS 0.3 px";
  model.pose_accuracy = ScenePoseAccuracy{{0.3, 0.003}, "estimated", PoseAccuracy{0.25, 0.0025},
                                          ScenePlacement{{0.2, 0.004}, 0.9, 1.6, PoseAccuracy{0.6, 0.007}, "weak"}};
  testing::ScopedTempDir dir;
  WriteSceneModel(model, dir.path() / "scene_model.json");
  const SceneModel read = ReadSceneModel(dir.path() / "scene_model.json");
  ASSERT_EQ(read.frames.size(), 3u);
  EXPECT_THAT(read.frames[2].world_from_camera, testing::Rigid3dNear(model.frames[2].world_from_camera, 1e-9, 1e-12));
  EXPECT_EQ(read.point_cloud, "point_cloud.ply");
  EXPECT_EQ(*read.table_plane, *model.table_plane);
  ASSERT_EQ(read.primitives.size(), 2u);
  EXPECT_EQ(read.primitives[0].shape.type, Primitive::Type::kCylinder);
  EXPECT_NEAR(read.primitives[0].shape.radius(), 0.03, 1e-15);
  EXPECT_EQ(read.primitives[1].shape.size, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(read.primitives[1].views, 5);
  ASSERT_EQ(read.objects.size(), 1u);
  EXPECT_EQ(read.objects[0].name, "Ketchup");
  EXPECT_EQ(read.objects[0].detector, "shape");
  EXPECT_EQ(read.levels, model.levels);
  EXPECT_EQ(read.stages, model.stages);
  EXPECT_EQ(read.sparse_points, "sparse_points.ply");
  EXPECT_EQ(read.camera_mask, "camera_mask.png");
  EXPECT_EQ(read.kinematic_camera_from_camera->translation, Eigen::Vector3d(0.001, 0.002, 0.003));
  EXPECT_FALSE(read.frames[0].depth_range);
  EXPECT_EQ(read.frames[1].depth_range->second, 0.9);
  EXPECT_EQ(read.frames[0].depth_map, "");
  EXPECT_EQ(read.frames[2].depth_map, "depth/000002.png");
  EXPECT_EQ(read.timings_s.at("level1"), 1.5);
  EXPECT_TRUE(read.frames[0].registration.registered);
  EXPECT_FALSE(read.frames[0].registration.keyframe);
  EXPECT_EQ(read.frames[0].registration.note, "tracked from keyframes 1 and 2 on 40 points, RMS 0.3 px");
  EXPECT_TRUE(read.frames[1].registration.keyframe);
  EXPECT_FALSE(read.frames[1].registration.registered);
  EXPECT_EQ(read.frames[1].registration.note, "the same image as frame 0");
  EXPECT_FALSE(read.frames[1].registration.correction);
  ASSERT_TRUE(read.frames[2].registration.correction);
  EXPECT_EQ(read.frames[2].registration.correction->rotation_deg, 2.5);
  EXPECT_EQ(read.frames[2].registration.correction->translation_m, 0.1);
  EXPECT_EQ(read.frames[2].registration.correction->sigmas, 4.0);
  EXPECT_EQ(read.frames[2].registration.suspect, "a correction of 4 sigmas");
  EXPECT_EQ(read.frames[1].registration.suspect, "");
  EXPECT_TRUE(read.frames[2].registration.prior_replaced);
  EXPECT_EQ(read.pose_accuracy->used.translation_m, 0.003);
  EXPECT_EQ(read.pose_accuracy->source, "estimated");
  EXPECT_EQ(read.pose_accuracy->estimated->rotation_deg, 0.25);
  EXPECT_FALSE(read.frames[1].registration.placement);
  EXPECT_EQ(read.frames[2].registration.placement->translation_m, 0.004);
  const ScenePlacement& placement = *read.pose_accuracy->placement;
  EXPECT_EQ(placement.median.rotation_deg, 0.2);
  EXPECT_EQ(placement.correlation, 0.9);
  EXPECT_EQ(placement.independent_frames, 1.6);
  EXPECT_EQ(placement.hand_eye->translation_m, 0.007);
  EXPECT_EQ(placement.warning, "weak");
  EXPECT_THAT([&] { ReadSceneModel(dir.path() / "scene_model.json", 4); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("has 3 frames but the capture has 4")));
}

TEST(SceneModel, ObjectInstanceNamesAreOnePerObjectWithoutWhitespace) {
  SceneModel model;
  for (const char* name : {"Soup Can", "Ketchup", "Soup\tCan", ""}) {
    SceneObject object;
    object.name = name;
    model.objects.push_back(object);
  }
  EXPECT_EQ(ObjectInstanceNames(model), (std::vector<std::string>{"Soup_Can", "Ketchup", "Soup_Can_2", "object"}));
  EXPECT_EQ(PrimitiveName(7), "primitive_007");
}

TEST(GroundTruth, RoundTripAndFrameCountCheck) {
  GroundTruth truth;
  truth.world_from_camera.resize(4);
  truth.objects.push_back({"Can", Rigid3d({1, 0, 0, 0}, {0.1, 0, 0.8}), 3});
  truth.primitives.push_back({Primitive::Cuboid({}, {0.05, 0.06, 0.07}), 1, "primitive", ""});
  truth.primitives.push_back({Primitive::Cylinder({}, 0.03, 0.2), 2, "bottle", "truth/shapes/002.ply"});
  truth.surface = "groundtruth_surface.ply";
  truth.true_camera_from_kinematic_camera = Rigid3d({1, 0, 0, 0}, {0.005, 0, 0});
  testing::ScopedTempDir dir;
  WriteGroundTruth(truth, dir.path() / "groundtruth.json");
  const GroundTruth read = ReadGroundTruth(dir.path() / "groundtruth.json", 4);
  EXPECT_EQ(read.objects[0].instance_id, 3);
  EXPECT_EQ(read.primitives[0].shape.size, Eigen::Vector3d(0.05, 0.06, 0.07));
  EXPECT_EQ(read.primitives[0].kind, "primitive");
  EXPECT_EQ(read.primitives[1].kind, "bottle");
  EXPECT_EQ(read.primitives[0].mesh, "");
  EXPECT_EQ(read.primitives[1].mesh, "truth/shapes/002.ply");
  EXPECT_EQ(read.surface, "groundtruth_surface.ply");
  EXPECT_EQ(read.true_camera_from_kinematic_camera->translation.x(), 0.005);
  EXPECT_THAT([&] { ReadGroundTruth(dir.path() / "groundtruth.json", 5); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  ::testing::HasSubstr("has 4 frames but scene.json has 5")));
}

}  // namespace
}  // namespace mvf
