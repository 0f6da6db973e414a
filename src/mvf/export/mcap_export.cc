#include "mvf/export/mcap_export.h"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mvf/export/planner_exports.h"
#include "mvf/grasp/grasps_json.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/ros/mcap_writer.h"
#include "mvf/ros/ros_message_writer.h"

namespace mvf {
namespace {

constexpr const char* kWorld = "world";
constexpr const char* kCameraFrame = "camera_color_optical_frame";

// A ROS name part: letters, digits and underscores (others become '_'), not starting with a digit.
std::string RosName(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out.insert(0, "object_");
  return out;
}

// rosbag2's QoS profile of a latched topic (reliable, transient local: a late subscriber, as
// RViz's TF listener on /tf_static, still gets the one message), in the YAML it keeps per topic.
const std::map<std::string, std::string>& Latched() {
  static const std::map<std::string, std::string> metadata = {
      {"offered_qos_profiles",
       "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
       "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n"
       "    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false"}};
  return metadata;
}

// A YAML double-quoted string.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') out += "\\n";
    else if (c == '"' || c == '\\') out += std::string("\\") + c;
    else out += c;
  }
  return out + "\"";
}

}  // namespace

bool McapExportOptions::Check(std::string* why) const {
  if (!(frame_period_s > 0) || !std::isfinite(start_s)) {
    *why = "frame_period_s must be > 0 and start_s finite";
    return false;
  }
  return true;
}

McapExportSummary ExportSceneMcap(const Capture& capture, const SceneModel& model, const std::filesystem::path& out,
                                  const std::vector<ObjectModel>& models, const std::filesystem::path& bag_folder,
                                  const McapExportOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("MCAP export options: " + why);
  if (model.frames.size() != capture.frames.size()) {
    throw std::runtime_error(out.string() + ": the scene model has " + std::to_string(model.frames.size()) + " frames, the capture " +
                             std::to_string(capture.frames.size()));
  }
  McapExportSummary summary;
  summary.file = bag_folder / "scene.mcap";
  McapWriter writer(summary.file);
  const std::uint16_t tf = writer.AddChannel("/tf", "tf2_msgs/msg/TFMessage");
  const std::uint16_t tf_static = writer.AddChannel("/tf_static", "tf2_msgs/msg/TFMessage", Latched());
  const std::uint16_t image = writer.AddChannel("/camera/color/image_raw/compressed", "sensor_msgs/msg/CompressedImage");
  const std::uint16_t info = writer.AddChannel("/camera/color/camera_info", "sensor_msgs/msg/CameraInfo");
  const std::uint16_t depth = writer.AddChannel("/camera/depth/image_raw", "sensor_msgs/msg/Image");
  const std::uint16_t depth_info = writer.AddChannel("/camera/depth/camera_info", "sensor_msgs/msg/CameraInfo");
  const std::uint16_t cloud_channel = writer.AddChannel("/scene/cloud", "sensor_msgs/msg/PointCloud2", Latched());
  const std::uint16_t markers_channel = writer.AddChannel("/scene/markers", "visualization_msgs/msg/MarkerArray", Latched());
  // Two instances of one model are two frames and two topics (io/scene_model.h's names).
  const std::vector<std::string> object_names = ObjectInstanceNames(model);
  std::vector<std::uint16_t> object_channels;
  for (const std::string& name : object_names) {
    object_channels.push_back(writer.AddChannel("/scene/objects/" + RosName(name) + "/pose", "geometry_msgs/msg/PoseStamped", Latched()));
  }
  // The grasps: per object with any, its ranked gripper poses.
  std::optional<GraspPlan> grasps;
  if (!model.grasps.empty()) grasps = ReadGraspPlan(out / model.grasps);
  std::vector<std::uint16_t> grasp_channels;
  if (grasps) {
    for (const ObjectGrasps& object : grasps->objects) {
      grasp_channels.push_back(object.grasps.empty() ? 0
                                                     : writer.AddChannel("/scene/grasps/" + RosName(object.object),
                                                                         "geometry_msgs/msg/PoseArray", Latched()));
    }
  }

  const auto frame_time = [&](std::size_t i) {
    const double seconds = capture.frames[i].stamp_s ? *capture.frames[i].stamp_s : options.start_s + options.frame_period_s * static_cast<double>(i);
    return static_cast<RosTimeNs>(std::llround(seconds * 1e9));
  };
  const RosTimeNs start = frame_time(0);
  const RosHeader world_header{start, kWorld};

  // The static scene first, at the first frame's time: object frames, the cloud, the markers.
  std::vector<RosTransform> object_frames;
  for (std::size_t j = 0; j < model.objects.size(); ++j) {
    object_frames.push_back({world_header, RosName(object_names[j]), model.objects[j].world_from_object});
  }
  if (!object_frames.empty()) writer.Write(tf_static, start, EncodeTfMessage(object_frames));
  for (std::size_t j = 0; j < model.objects.size(); ++j) {
    writer.Write(object_channels[j], start, EncodePoseStamped(world_header, model.objects[j].world_from_object));
  }
  summary.objects = model.objects.size();
  if (!model.point_cloud.empty()) {
    const PointCloud cloud = ReadPointCloudPly(out / model.point_cloud);
    const CloudLabels labels = LabelCloud(cloud, model, models);
    std::vector<std::uint8_t> label_bytes(labels.label.size());
    for (std::size_t i = 0; i < labels.label.size(); ++i) label_bytes[i] = static_cast<std::uint8_t>(labels.label[i]);
    writer.Write(cloud_channel, start, EncodePointCloud(world_header, cloud.points, cloud.colors, label_bytes));
    summary.cloud_points = cloud.size();
  }
  std::vector<RosMarker> markers;
  if (const std::optional<Rigid3d> world_from_table = TableSlabPose(model, 0.001)) {
    RosMarker table;
    table.ns = "table";
    table.type = RosMarker::kCube;
    table.pose = *world_from_table;
    table.scale = Eigen::Vector3d(1.0, 1.0, 0.001);
    table.color = Eigen::Vector4f(0.6f, 0.5f, 0.4f, 0.5f);
    markers.push_back(table);
  }
  for (std::size_t k = 0; k < model.primitives.size(); ++k) {
    const Primitive& shape = model.primitives[k].shape;
    RosMarker marker;
    marker.ns = "primitives";
    marker.id = static_cast<std::int32_t>(k);
    marker.type = shape.type == Primitive::Type::kCuboid ? RosMarker::kCube : RosMarker::kCylinder;
    marker.pose = shape.world_from_shape;
    marker.scale = shape.size;
    marker.color = Eigen::Vector4f(0.2f, 0.6f, 1.0f, 0.8f);
    markers.push_back(marker);
  }
  for (std::size_t j = 0; j < model.objects.size(); ++j) {
    const SceneObject& object = model.objects[j];
    RosMarker marker;
    marker.ns = "objects";
    marker.id = static_cast<std::int32_t>(j);
    marker.text = object_names[j];
    marker.pose = object.world_from_object;
    marker.color = Eigen::Vector4f(1.0f, 0.6f, 0.2f, 1.0f);
    for (std::size_t o = 0; o < capture.objects.size(); ++o) {
      if (capture.objects[o].name != object.name) continue;
      marker.type = RosMarker::kMeshResource;
      marker.mesh_resource = "file://" + std::filesystem::absolute(capture.MeshPath(o)).lexically_normal().string();
      marker.scale = Eigen::Vector3d::Constant(capture.objects[o].mesh_scale);
    }
    markers.push_back(marker);
  }
  if (grasps) {
    for (std::size_t g = 0; g < grasps->objects.size(); ++g) {
      const ObjectGrasps& object = grasps->objects[g];
      if (object.grasps.empty()) continue;
      std::vector<Rigid3d> poses;
      for (const Grasp& grasp : object.grasps) poses.push_back(grasp.world_from_gripper);
      writer.Write(grasp_channels[g], start, EncodePoseArray(world_header, poses));
      // The best one as the gripper's three boxes.
      const Grasp& best = object.grasps.front();
      const std::array<GripperBox, 3> boxes = GripperBoxes(grasps->gripper, best.opening);
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        RosMarker marker;
        marker.ns = "grasps";
        marker.id = static_cast<std::int32_t>(3 * g + b);
        marker.type = RosMarker::kCube;
        marker.pose = best.world_from_gripper * Rigid3d(Eigen::Quaterniond::Identity(), boxes[b].centre);
        marker.scale = boxes[b].size;
        marker.color = Eigen::Vector4f(0.6f, 0.1f, 0.6f, 0.6f);
        marker.text = object.object;
        markers.push_back(marker);
      }
    }
  }
  writer.Write(markers_channel, start, EncodeMarkerArray(world_header, markers));
  summary.markers = markers.size();

  // Then every frame in time order: its pose on /tf, its image and camera, its depth map.
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const RosTimeNs time = frame_time(i);
    const RosHeader header{time, kCameraFrame};
    writer.Write(tf, time, EncodeTfMessage({{{time, kWorld}, kCameraFrame, model.frames[i].world_from_camera}}));
    const std::string bytes = ReadFileToString(capture.ImagePath(i));
    const std::string extension = capture.ImagePath(i).extension().string();
    const std::string format = extension == ".png" || extension == ".PNG" ? "png" : "jpeg";
    writer.Write(image, time, EncodeCompressedImage(header, format, {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}));
    const std::vector<std::uint8_t> camera_info = EncodeCameraInfo(header, capture.frames[i].camera);
    writer.Write(info, time, camera_info);
    ++summary.images;
    if (model.frames[i].depth_map.empty()) continue;
    const cv::Mat millimetres = ReadDepthImage(out / model.frames[i].depth_map);
    const cv::Mat packed = millimetres.isContinuous() ? millimetres : millimetres.clone();
    writer.Write(depth, time,
                 EncodeDepthImage(header, packed.cols, packed.rows, {packed.ptr<std::uint16_t>(), packed.total()}));
    writer.Write(depth_info, time, camera_info);
    ++summary.depth_maps;
  }
  const std::vector<McapWriter::ChannelInfo> channels = writer.Channels();
  writer.Close();
  summary.messages = writer.message_count();
  summary.bytes = std::filesystem::file_size(summary.file);

  // rosbag2's metadata.yaml, so that `ros2 bag play` and `ros2 bag info` take the folder.
  const RosTimeNs end = frame_time(capture.frames.size() - 1);
  std::ostringstream yaml;
  yaml << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  duration:\n    nanoseconds: " << end - start
       << "\n  starting_time:\n    nanoseconds_since_epoch: " << start << "\n  message_count: " << summary.messages
       << "\n  topics_with_message_count:\n";
  for (const McapWriter::ChannelInfo& channel : channels) {
    const auto qos = channel.metadata.find("offered_qos_profiles");
    yaml << "    - topic_metadata:\n        name: " << channel.topic << "\n        type: " << channel.type
         << "\n        serialization_format: cdr\n        offered_qos_profiles: "
         << Quoted(qos == channel.metadata.end() ? "" : qos->second) << "\n      message_count: " << channel.messages << "\n";
  }
  yaml << "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n"
       << "    - scene.mcap\n  files:\n    - path: scene.mcap\n      starting_time:\n        nanoseconds_since_epoch: " << start
       << "\n      duration:\n        nanoseconds: " << end - start << "\n      message_count: " << summary.messages << "\n";
  WriteFileAtomically(bag_folder / "metadata.yaml", yaml.str());
  return summary;
}

}  // namespace mvf
