// The importers of other tools' recordings: each makes a capture folder (src/mvf/import/).
#include <cstdio>
#include <sstream>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/import/bag_import.h"
#include "mvf/import/text_captures.h"
#include "mvf/util/text_table.h"

namespace mvf::cli {
namespace {

struct BagFlags {
  std::string bag, out;
  bool list = false;
  BagImportOptions options;
};

void AddBagFlags(CLI::App& app, BagFlags* flags, const char* what) {
  app.add_option("bag", flags->bag, what)->required();
  app.add_option("-o,--out", flags->out, "capture folder to create (required unless --list)");
  app.add_flag("--list", flags->list, "list the bag's topics and TF edges, import nothing");
  BagImportOptions& o = flags->options;
  app.add_option("--image-topic", o.image_topic, "sensor_msgs Image or CompressedImage topic (default: the bag's only one)");
  app.add_option("--camera-info-topic", o.camera_info_topic,
                 "sensor_msgs CameraInfo topic (default: the image topic's sibling camera_info, else the only one)");
  app.add_option("--world-frame", o.world_frame, "TF frame of the capture's world (default: the root of the camera's TF tree)");
  app.add_option("--camera-frame", o.camera_frame, "the camera's optical TF frame (default: the images' header.frame_id)");
  app.add_option("--every", o.every, "keep every N-th image")->check(CLI::PositiveNumber);
  app.add_option("--min-baseline-m", o.min_baseline_m, "keep an image once the camera moved this far from the last kept one")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--min-rotation-deg", o.min_rotation_deg, "... or turned this far")->check(CLI::NonNegativeNumber);
  app.add_option("--time-offset-s", o.time_offset_s, "added to each image stamp before TF is looked up (camera clock offset)");
  app.add_option("--max-outside-tf", o.max_outside_tf_fraction,
                 "images outside TF's samples are left out up to this share of them; more is an error")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--imu-topic", o.imu_topic,
                 "sensor_msgs/Imu topic whose accelerometer states the capture's gravity (default: the bag's only one; "
                 "none: no gravity)");
}

// --list: the topics as `ros2 bag info` shows them, then the TF tree's edges.
int PrintBagDescription(const Bag& bag) {
  const BagDescription description = DescribeBag(bag);
  std::printf("bag: %s\n%zu messages, %.6f to %.6f s\n\n", bag.path().c_str(), description.messages, description.first_log_s,
              description.last_log_s);
  TextTable topics({"topic", "type", "messages"});
  for (const BagDescription::Topic& topic : description.topics) topics.AddRow({topic.name, topic.type, std::to_string(topic.messages)});
  TextTable edges({"TF parent", "child", "kind", "samples", "first s", "last s"});
  for (const TfBuffer::EdgeInfo& edge : description.tf_edges) {
    edges.AddRow({edge.parent, edge.child, edge.is_static ? "static" : "moving", std::to_string(edge.samples),
                  FormatFixed(static_cast<double>(edge.first_ns) * 1e-9, 6), FormatFixed(static_cast<double>(edge.last_ns) * 1e-9, 6)});
  }
  std::printf("%s\n%s", topics.ToString().c_str(), edges.ToString().c_str());
  return 0;
}

// The bag imported into --out, or listed with --list.
int ImportOrList(const char* command, const Bag& bag, const BagFlags& flags) {
  if (flags.list) return PrintBagDescription(bag);
  if (flags.out.empty()) throw std::runtime_error("-o/--out: the capture folder to create is required (or --list)");
  const BagImportSummary s = ImportBag(bag, flags.options, flags.out);
  const std::string& out = flags.out;
  std::printf("%s: %zu of %zu images on %s (%s), camera from %s\n", command, s.frames, s.images_on_topic, s.image_topic.c_str(),
              s.image_type.c_str(), s.camera_info_topic.c_str());
  std::printf("poses: world_from_camera = '%s' from '%s' along %zu TF edges (%zu moving), largest TF gap %.4f s\n",
              s.world_frame.c_str(), s.camera_frame.c_str(), s.tf_edges, s.moving_tf_edges, s.largest_tf_gap_s);
  if (s.gravity) {
    std::printf("gravity: [%.4f, %.4f, %.4f] in '%s', from %zu readings of %s\n", s.gravity->x(), s.gravity->y(), s.gravity->z(),
                s.world_frame.c_str(), s.imu_samples, s.imu_topic.c_str());
  }
  std::printf("stamps: %.6f to %.6f s\ncapture: %s\n", s.first_stamp_s, s.last_stamp_s, out.c_str());
  return 0;
}

// "fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]" as a camera (size from the images).
Camera ParseCamera(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    try {
      values.push_back(std::stod(item));
    } catch (const std::exception&) {
      throw CLI::ValidationError("--camera", "'" + item + "' is not a number");
    }
  }
  if (values.size() != 4 && values.size() != 8 && values.size() != 9) {
    throw CLI::ValidationError("--camera", "expected fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]");
  }
  Camera camera;
  camera.fx = values[0];
  camera.fy = values[1];
  camera.cx = values[2];
  camera.cy = values[3];
  for (std::size_t i = 4; i < values.size(); ++i) camera.distortion[i - 4] = values[i];
  return camera;
}

}  // namespace

int ImportRos2Command(int argc, char** argv) {
  CLI::App app("Make a capture from a ROS 2 bag: a bag folder (metadata.yaml with MCAP or sqlite3 storage), or one .mcap or "
               ".db3 file. Images of one topic, the camera of its CameraInfo, poses along TF at each image's header stamp.",
               "mvfusion import-ros2");
  BagFlags flags;
  AddBagFlags(app, &flags, "bag folder, .mcap or .db3 file");
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  return ImportOrList("import-ros2", *OpenRos2Bag(flags.bag), flags);
}

int ImportRos1Command(int argc, char** argv) {
  CLI::App app("Make a capture from a ROS 1 bag (format 2.0; chunks none, bz2 or lz4): images of one topic, the camera of its "
               "CameraInfo, poses along TF at each image's header stamp.",
               "mvfusion import-ros1");
  BagFlags flags;
  AddBagFlags(app, &flags, ".bag file");
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  return ImportOrList("import-ros1", *OpenRos1Bag(flags.bag), flags);
}

int ImportTransformsCommand(int argc, char** argv) {
  CLI::App app("Make a capture from a nerfstudio or instant-ngp transforms.json and its images (OpenGL camera axes, "
               "applied_transform and applied_scale undone).",
               "mvfusion import-transforms");
  std::string file, out;
  app.add_option("transforms", file, "transforms.json (the image paths are relative to its folder)")->required();
  app.add_option("-o,--out", out, "capture folder to create")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  const TextImportSummary summary = ImportTransformsJson(file, out);
  std::printf("import-transforms: %zu frames (%s)\ncapture: %s\n", summary.frames, summary.note.c_str(), out.c_str());
  return 0;
}

int ImportTumCommand(int argc, char** argv) {
  CLI::App app("Make a capture from a TUM RGB-D folder: rgb.txt and groundtruth.txt, each image with the pose at its "
               "timestamp.",
               "mvfusion import-tum");
  std::string folder, out, camera;
  TumImportOptions options;
  app.add_option("folder", folder, "TUM RGB-D sequence folder")->required();
  app.add_option("-o,--out", out, "capture folder to create")->required();
  app.add_option("--camera", camera, "the colour camera: fx,fy,cx,cy[,k1,k2,p1,p2[,k3]] (TUM lists them per sensor)")->required();
  app.add_option("--max-time-difference-s", options.max_time_difference_s,
                 "an image farther than this from every pose is left out")->check(CLI::PositiveNumber);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  options.camera = ParseCamera(camera);
  const TextImportSummary summary = ImportTumRgbd(folder, options, out);
  std::printf("import-tum: %zu frames (%zu images without a pose within %.3f s left out)\ncapture: %s\n", summary.frames,
              summary.skipped, options.max_time_difference_s, out.c_str());
  return 0;
}

int ImportBopCommand(int argc, char** argv) {
  CLI::App app("Make a capture from a BOP scene folder (scene_camera.json with camera poses, rgb/) and the dataset's models; "
               "with scene_gt.json also a groundtruth.json, so that `eval` scores the run.",
               "mvfusion import-bop");
  std::string scene, models, out;
  app.add_option("scene", scene, "BOP scene folder, e.g. DATASET/test/000001")->required();
  app.add_option("--models", models, "models folder with models_info.json (default: the scene's ../../models)");
  app.add_option("-o,--out", out, "capture folder to create")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  const TextImportSummary summary = ImportBopScene(scene, models, out);
  std::printf("import-bop: %zu frames, %zu known objects, %zu placed in groundtruth.json%s%s\ncapture: %s\n", summary.frames,
              summary.objects, summary.placed_objects, summary.note.empty() ? "" : "\nnote: ", summary.note.c_str(), out.c_str());
  return 0;
}

}  // namespace mvf::cli
