#include "mvf/export/planner_exports.h"

#include <fstream>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <urdf_parser/urdf_parser.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A box and a cylinder on a table z = 0 (the cloud), and a known cube.
struct Scene {
  SceneModel model;
  PointCloud cloud;
  std::vector<ObjectModel> models;
};

Scene MakeScene() {
  Scene scene;
  scene.model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.1, 0, 0.05}), {0.1, 0.06, 0.1}), 0.9, 5, ""});
  scene.model.primitives.push_back({Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.1, 0, 0.06}), 0.03, 0.12), 0.8, 4, ""});
  scene.models.push_back(MakeObjectModel("Cube", MakeBoxMesh({0.05, 0.05, 0.05}), Symmetry::kNone));
  const Rigid3d cube_pose = Rigid3d::FromRotationVector({0, 0, 0.3}, {0, 0.15, 0.025});
  scene.model.objects.push_back({"Cube", cube_pose, 0.7, 12});
  scene.model.objects.push_back({"Cube", Rigid3d({1, 0, 0, 0}, {0, -0.15, 0.025}), 0.6, 9});
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) scene.cloud.points.emplace_back(0.01f * i + 0.0025f, 0.01f * j + 0.0025f, 0.0025f);
  }
  return scene;
}

std::vector<std::string> Lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The URDF read back by liburdfdom (Debian), the parser ROS, Gazebo and MoveIt use.
TEST(WriteSceneUrdf, LiburdfdomReadsEveryLinkAtItsPose) {
  testing::ScopedTempDir dir;
  Scene scene = MakeScene();
  scene.model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  SceneFrame frame;
  frame.world_from_camera = Rigid3d({1, 0, 0, 0}, {0.2, 0.1, 0.5});
  scene.model.frames.push_back(frame);
  scene.model.primitives[1].shape.world_from_shape = Rigid3d::FromRotationVector({0.4, -0.2, 2.5}, {-0.1, 0, 0.06});
  Capture capture;
  capture.folder = "/data/capture";
  capture.objects.push_back({"Cube", "models/cube.obj", 0.01, Symmetry::kNone, std::nullopt});
  WriteSceneUrdf(dir.path() / "scene.urdf", "my table", scene.model, capture);
  std::ifstream file(dir.path() / "scene.urdf");
  const std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const urdf::ModelInterfaceSharedPtr robot = urdf::parseURDF(xml);
  ASSERT_NE(robot, nullptr);
  EXPECT_EQ(robot->getName(), "my_table");
  EXPECT_EQ(robot->getRoot()->name, "world");
  EXPECT_EQ(robot->links_.size(), 1u + 1 + 2 + 2);  // world, table, two primitives, two cubes
  const auto expect_pose = [&](const std::string& link, const Rigid3d& expected) {
    const urdf::JointConstSharedPtr joint = robot->getJoint(link + "_joint");
    ASSERT_NE(joint, nullptr) << link;
    EXPECT_EQ(joint->type, urdf::Joint::FIXED);
    EXPECT_EQ(joint->parent_link_name, "world");
    const urdf::Pose& pose = joint->parent_to_joint_origin_transform;
    EXPECT_NEAR(pose.position.x, expected.translation.x(), 1e-12) << link;
    EXPECT_NEAR(pose.position.y, expected.translation.y(), 1e-12) << link;
    EXPECT_NEAR(pose.position.z, expected.translation.z(), 1e-12) << link;
    double x, y, z, w;
    pose.rotation.getQuaternion(x, y, z, w);
    EXPECT_LT(Eigen::Quaterniond(w, x, y, z).angularDistance(expected.rotation), 1e-9) << link;
  };
  expect_pose("primitive_000", scene.model.primitives[0].shape.world_from_shape);
  expect_pose("primitive_001", scene.model.primitives[1].shape.world_from_shape);
  expect_pose("Cube", scene.model.objects[0].world_from_object);
  expect_pose("Cube_2", scene.model.objects[1].world_from_object);
  const auto box = std::dynamic_pointer_cast<urdf::Box>(robot->getLink("primitive_000")->collision->geometry);
  ASSERT_NE(box, nullptr);
  EXPECT_DOUBLE_EQ(box->dim.y, 0.06);
  const auto cylinder = std::dynamic_pointer_cast<urdf::Cylinder>(robot->getLink("primitive_001")->visual->geometry);
  ASSERT_NE(cylinder, nullptr);
  EXPECT_DOUBLE_EQ(cylinder->radius, 0.03);
  EXPECT_DOUBLE_EQ(cylinder->length, 0.12);
  const auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(robot->getLink("Cube")->visual->geometry);
  ASSERT_NE(mesh, nullptr);
  EXPECT_EQ(mesh->filename, "file:///data/capture/models/cube.obj");
  EXPECT_DOUBLE_EQ(mesh->scale.x, 0.01);
  const urdf::JointConstSharedPtr table = robot->getJoint("table_joint");
  ASSERT_NE(table, nullptr);
  EXPECT_NEAR(table->parent_to_joint_origin_transform.position.z, -0.01, 1e-12);  // the slab's centre under the plane
}

TEST(WriteMoveItScene, WritesEveryObjectInTheMoveItTextFormat) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene();
  WriteMoveItScene(dir.path() / "scene.scene", "my table", scene.model, scene.models);
  const std::vector<std::string> lines = Lines(dir.path() / "scene.scene");
  ASSERT_GT(lines.size(), 20u);
  EXPECT_EQ(lines.front(), "my_table");
  EXPECT_EQ(lines.back(), ".");
  // The box and the cylinder with their sizes, centres and identity orientations; then the cubes:
  // meshes of 24 vertices and 12 triangles.
  const std::vector<std::pair<std::size_t, std::string>> expected = {
      {1, "* primitive_000"}, {2, "1"},         {3, "box"},  {4, "0.1 0.06 0.1"}, {5, "0.1 0 0.05"},
      {6, "0 0 0 1"},         {8, "* primitive_001"}, {10, "cylinder"}, {11, "0.03 0.12"}, {15, "* Cube"},
      {17, "mesh"},           {18, "24 12"}};
  for (const auto& [index, text] : expected) EXPECT_EQ(lines[index], text) << "line " << index;
  const std::size_t after_mesh = 19 + 24 + 12;
  EXPECT_EQ(lines[after_mesh], "0 0.15 0.025");
  std::istringstream quaternion(lines[after_mesh + 1]);
  double x, y, z, w;
  quaternion >> x >> y >> z >> w;
  EXPECT_NEAR(z, std::sin(0.15), 1e-9);
  EXPECT_NEAR(w, std::cos(0.15), 1e-9);
  EXPECT_EQ(lines[after_mesh + 3], "* Cube_2");  // the second instance renamed
}

TEST(WriteOctoMap, OccupiesTheSolidsTheObjectsAndTheCloudOnly) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene();
  OctoMapOptions options;
  options.resolution_m = 0.005;
  const std::size_t occupied = WriteOctoMap(dir.path() / "map.bt", scene.cloud, scene.model, scene.models, options);
  EXPECT_GT(occupied, 100u);
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir.path() / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.005);
  const auto occupied_at = [&](double x, double y, double z) {
    const octomap::OcTreeNode* node = tree.search(x, y, z);
    return node != nullptr && tree.isNodeOccupied(node);
  };
  EXPECT_TRUE(occupied_at(0.1, 0, 0.05));       // inside the box
  EXPECT_TRUE(occupied_at(0.14, 0.02, 0.09));   // near its corner
  EXPECT_TRUE(occupied_at(-0.1, 0, 0.06));      // inside the cylinder
  EXPECT_FALSE(occupied_at(-0.072, 0.028, 0.06));  // in its bounding box, outside the round
  EXPECT_TRUE(occupied_at(0, 0.15 + 0.025, 0.025));  // a face of the first cube
  EXPECT_TRUE(occupied_at(0.1525, -0.1475, 0.0025));  // the cloud (table)
  EXPECT_FALSE(occupied_at(0, 0, 0.3));         // empty space above the table
}

}  // namespace
}  // namespace mvf
