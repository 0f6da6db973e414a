// The MCAP export read back by independent readers: @mcap/core's indexed reader and
// @foxglove/rosmsg2-serialization (import/testdata/read_mcap.mjs), on a generated capture with a
// scene model made by hand (refined poses, two depth maps, a cloud, a primitive of each kind and a
// known object).
#include "mvf/export/mcap_export.h"

#include <algorithm>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/grasp/grasps_json.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

std::vector<const nlohmann::json*> On(const nlohmann::json& read, const std::string& topic) {
  std::vector<const nlohmann::json*> messages;
  for (const nlohmann::json& message : read["messages"]) {
    if (message["topic"] == topic) messages.push_back(&message["message"]);
  }
  return messages;
}

TEST(McapExport, IndependentReadersGetEveryMessageBack) {
  testing::ScopedTempDir dir;
  Synthesize(SmallTestCaptureOptions(4, 1), dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  ASSERT_FALSE(capture.objects.empty());

  const fs::path out = dir.path() / "out";
  SceneModel model;
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    SceneFrame frame;
    frame.image = capture.frames[i].image;
    frame.world_from_camera = Rigid3d::FromRotationVector(Eigen::Vector3d(0.01 * i, 0, 0), Eigen::Vector3d::Zero()) *
                              capture.frames[i].world_from_camera;
    model.frames.push_back(frame);
  }
  cv::Mat depth(120, 160, CV_16U, cv::Scalar(0));
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(400 + u + v);
  }
  for (int i : {1, 3}) {
    model.frames[i].depth_map = "depth/00000" + std::to_string(i) + ".png";
    WriteImage(out / model.frames[i].depth_map, depth);
  }
  PointCloud cloud;
  for (int i = 0; i < 50; ++i) {
    cloud.points.emplace_back(0.01f * i, 0.02f, 0.7f);
    cloud.colors.emplace_back(1.0f, 0.5f, 0.0f);
  }
  WritePointCloudPly(out / "point_cloud.ply", cloud);
  model.point_cloud = "point_cloud.ply";
  model.table_plane = Eigen::Vector4d(0, 0, 1, -0.7);
  model.primitives.push_back({Primitive::Cuboid(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0.75)),
                                                Eigen::Vector3d(0.05, 0.06, 0.1)), 0.9, 3, ""});
  model.primitives.push_back({Primitive::Cylinder(Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.1, 0, 0.75)), 0.03, 0.1),
                              0.8, 3, ""});
  const Rigid3d world_from_object(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0, 0.1, 0.72));
  model.objects.push_back({capture.objects[0].name, world_from_object, 0.95, 4});
  model.objects.push_back({capture.objects[0].name, Rigid3d(world_from_object.rotation, Eigen::Vector3d(0, -0.25, 0.72)), 0.9, 3});

  const GraspPlan grasps = PlanGrasps(model, LoadObjectModels(capture), {}, Eigen::Vector3d::UnitZ(), GraspOptions{});
  ASSERT_FALSE(grasps.objects[0].grasps.empty());
  WriteGraspPlan(grasps, out / "grasps.json");
  model.grasps = "grasps.json";
  const std::size_t grasped = static_cast<std::size_t>(std::count_if(
      grasps.objects.begin(), grasps.objects.end(), [](const ObjectGrasps& o) { return !o.grasps.empty(); }));

  const McapExportSummary summary =
      ExportSceneMcap(capture, model, out, LoadObjectModels(capture), out / "rosbag");
  EXPECT_EQ(summary.images, 4u);
  EXPECT_EQ(summary.depth_maps, 2u);
  EXPECT_EQ(summary.cloud_points, 50u);
  EXPECT_EQ(summary.markers, 5u + 3 * grasped);  // table, two primitives, two objects, three boxes per best grasp
  EXPECT_TRUE(fs::is_regular_file(out / "rosbag" / "metadata.yaml"));

  const nlohmann::json read = nlohmann::json::parse(
      testing::CommandOutput("node " + (fs::path(MVF_IMPORT_WRITERS) / "read_mcap.mjs").string() + " " + summary.file.string()));
  EXPECT_EQ(read["profile"], "ros2");
  EXPECT_EQ(read["message_count"], summary.messages);
  EXPECT_EQ(read["messages"].size(), summary.messages);
  EXPECT_GE(read["chunk_count"], 1);
  std::map<std::string, std::string> types;
  for (const nlohmann::json& channel : read["channels"]) {
    types[channel["topic"]] = channel["type"];
    EXPECT_EQ(channel["encoding"], "cdr");
    EXPECT_EQ(channel["schema_encoding"], "ros2msg");
    if (channel["topic"] == "/tf_static") {
      EXPECT_NE(channel["metadata"]["offered_qos_profiles"].get<std::string>().find("durability: 1"), std::string::npos);
    }
  }
  EXPECT_EQ(types["/tf"], "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(types["/camera/color/image_raw/compressed"], "sensor_msgs/msg/CompressedImage");
  EXPECT_EQ(types["/scene/markers"], "visualization_msgs/msg/MarkerArray");
  const std::string object_topic = "/scene/objects/" + capture.objects[0].name + "/pose";
  EXPECT_EQ(types[object_topic], "geometry_msgs/msg/PoseStamped");
  // The second instance of one model: its own topic and frame, as the MoveIt scene names it.
  EXPECT_EQ(types["/scene/objects/" + capture.objects[0].name + "_2/pose"], "geometry_msgs/msg/PoseStamped");
  const std::vector<const nlohmann::json*> statics = On(read, "/tf_static");
  ASSERT_EQ(statics.size(), 1u);
  ASSERT_EQ((*statics[0])["transforms"].size(), 2u);
  EXPECT_EQ((*statics[0])["transforms"][1]["child_frame_id"], capture.objects[0].name + "_2");
  EXPECT_EQ((*statics[0])["transforms"][1]["transform"]["translation"]["y"].get<double>(), -0.25);
  // The grasps of the cuboid, ranked, to the last bit.
  EXPECT_EQ(types["/scene/grasps/primitive_000"], "geometry_msgs/msg/PoseArray");
  const std::vector<const nlohmann::json*> box_grasps = On(read, "/scene/grasps/primitive_000");
  ASSERT_EQ(box_grasps.size(), 1u);
  ASSERT_EQ((*box_grasps[0])["poses"].size(), grasps.objects[0].grasps.size());
  const Rigid3d read_back = ReadGraspPlan(out / "grasps.json").objects[0].grasps[1].world_from_gripper;
  EXPECT_EQ((*box_grasps[0])["poses"][1]["position"]["y"].get<double>(), read_back.translation.y());
  EXPECT_EQ((*box_grasps[0])["poses"][1]["orientation"]["w"].get<double>(), read_back.rotation.w());

  // The refined poses, to the last bit.
  const std::vector<const nlohmann::json*> tf = On(read, "/tf");
  ASSERT_EQ(tf.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const nlohmann::json& transform = (*tf[i])["transforms"][0];
    EXPECT_EQ(transform["header"]["frame_id"], "world");
    EXPECT_EQ(transform["child_frame_id"], "camera_color_optical_frame");
    EXPECT_EQ(transform["header"]["stamp"]["nanosec"], 100000000 * i);
    const Rigid3d& expected = model.frames[i].world_from_camera;
    EXPECT_EQ(transform["transform"]["translation"]["x"].get<double>(), expected.translation.x());
    EXPECT_EQ(transform["transform"]["translation"]["z"].get<double>(), expected.translation.z());
    EXPECT_EQ(transform["transform"]["rotation"]["w"].get<double>(), expected.rotation.w());
    EXPECT_EQ(transform["transform"]["rotation"]["y"].get<double>(), expected.rotation.y());
  }
  // The image bytes as the capture holds them.
  const std::vector<const nlohmann::json*> images = On(read, "/camera/color/image_raw/compressed");
  ASSERT_EQ(images.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string bytes = ReadFileToString(capture.ImagePath(i));
    long long sum = 0;
    for (unsigned char c : bytes) sum += c;
    EXPECT_EQ((*images[i])["data"]["length"], bytes.size());
    EXPECT_EQ((*images[i])["data"]["sum"], sum);
    EXPECT_EQ((*images[i])["format"], "png");
  }
  const std::vector<const nlohmann::json*> infos = On(read, "/camera/color/camera_info");
  ASSERT_EQ(infos.size(), 4u);
  EXPECT_EQ((*infos[0])["k"][0].get<double>(), capture.camera.fx);
  EXPECT_EQ((*infos[0])["k"][5].get<double>(), capture.camera.cy);
  EXPECT_EQ((*infos[0])["width"], 160);
  // Depth maps: 16UC1, every pixel.
  const std::vector<const nlohmann::json*> depths = On(read, "/camera/depth/image_raw");
  ASSERT_EQ(depths.size(), 2u);
  EXPECT_EQ((*depths[0])["encoding"], "16UC1");
  EXPECT_EQ((*depths[0])["step"], 320);
  EXPECT_EQ((*depths[0])["data"]["length"], 160 * 120 * 2);
  EXPECT_EQ(On(read, "/camera/depth/camera_info").size(), 2u);
  // The cloud: 50 points of 20 bytes, five fields.
  const std::vector<const nlohmann::json*> clouds = On(read, "/scene/cloud");
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ((*clouds[0])["width"], 50);
  EXPECT_EQ((*clouds[0])["point_step"], 20);
  EXPECT_EQ((*clouds[0])["fields"].size(), 5u);
  EXPECT_EQ((*clouds[0])["fields"][3]["name"], "rgb");
  EXPECT_EQ((*clouds[0])["data"]["length"], 50 * 20);
  // Markers and the object's pose.
  const std::vector<const nlohmann::json*> markers = On(read, "/scene/markers");
  ASSERT_EQ(markers.size(), 1u);
  const nlohmann::json& list = (*markers[0])["markers"];
  ASSERT_EQ(list.size(), 5u + 3 * grasped);
  EXPECT_EQ(list[4]["text"], capture.objects[0].name + "_2");
  EXPECT_EQ(list[5]["ns"], "grasps");
  EXPECT_EQ(list[1]["type"], 1);  // CUBE
  EXPECT_EQ(list[1]["scale"]["y"].get<double>(), 0.06);
  EXPECT_EQ(list[2]["type"], 3);  // CYLINDER
  EXPECT_EQ(list[2]["scale"]["x"].get<double>(), 0.06);
  EXPECT_EQ(list[3]["type"], 10);  // MESH_RESOURCE
  EXPECT_EQ(list[3]["mesh_resource"].get<std::string>().rfind("file:///", 0), 0u);
  const std::vector<const nlohmann::json*> poses = On(read, object_topic);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ((*poses[0])["pose"]["position"]["y"].get<double>(), world_from_object.translation.y());
  EXPECT_EQ((*poses[0])["pose"]["orientation"]["z"].get<double>(), world_from_object.rotation.z());
}

}  // namespace
}  // namespace mvf
