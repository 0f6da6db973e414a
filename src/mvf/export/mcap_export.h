// The scene as a ROS 2 recording: OUT/rosbag/scene.mcap with a metadata.yaml beside it, so that
// Foxglove and Rerun open the file and `ros2 bag play OUT/rosbag` replays it. Topics (frames as
// `ros2 topic list` and RViz show them; docs/formats.md lists the messages):
//   /tf                                 world -> camera_color_optical_frame, the refined pose of
//                                       every frame at its time
//   /tf_static                          world -> each known object's frame
//   /camera/color/image_raw/compressed  every image, its bytes as the capture holds them
//   /camera/color/camera_info           the camera, with each image
//   /camera/depth/image_raw             each fused depth map, 16UC1 millimetres on the colour grid
//   /camera/depth/camera_info           with each depth map
//   /scene/cloud                        the dense cloud: x y z rgb label (PointLabel of cloud_labels.h)
//   /scene/markers                      the table, primitives (cubes, cylinders) and known objects
//                                       (mesh resources at their poses), each object's best grasp
//                                       (the gripper's three boxes, ns "grasps")
//   /scene/objects/NAME/pose            each known object's pose
//   /scene/grasps/OBJECT                geometry_msgs/PoseArray: an object's grasps (grasps.json), ranked
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/io/capture.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"

namespace mvf {

struct McapExportOptions {
  // A frame's time: its capture stamp (frames[i].stamp_s), else start_s + i * frame_period_s.
  double start_s = 0;
  double frame_period_s = 0.1;  // > 0
  bool Check(std::string* why) const;
};

struct McapExportSummary {
  std::filesystem::path file;  // the .mcap
  std::size_t messages = 0, images = 0, depth_maps = 0, cloud_points = 0, markers = 0, objects = 0;
  std::uintmax_t bytes = 0;
};

// Writes `bag_folder`/scene.mcap and `bag_folder`/metadata.yaml from the finished run in `out`
// (its scene model `model`, depth maps and cloud) and its capture; `models` are the known objects'
// meshes (for the cloud's labels). Each file is written atomically. Throws std::runtime_error
// naming a file that cannot be read or written.
McapExportSummary ExportSceneMcap(const Capture& capture, const SceneModel& model, const std::filesystem::path& out,
                                  const std::vector<ObjectModel>& models, const std::filesystem::path& bag_folder,
                                  const McapExportOptions& options = {});

}  // namespace mvf
