// The exporters of a finished run to other tools' formats.
#include <chrono>
#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/io/capture.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/scene/mcap_export.h"

namespace mvf::cli {

int ExportMcapCommand(int argc, char** argv) {
  CLI::App app("Write a finished run as a ROS 2 bag: OUT/rosbag/scene.mcap (Foxglove, Rerun) and metadata.yaml "
               "(ros2 bag play OUT/rosbag): TF, images, camera info, depth maps, the cloud, markers and object poses.",
               "mvfusion export-mcap");
  std::string capture_folder, out, bag;
  McapExportOptions options;
  app.add_option("capture", capture_folder, "the capture the run read")->required();
  app.add_option("out", out, "the run's output folder (scene_model.json)")->required();
  app.add_option("-o,--bag", bag, "bag folder to write (default OUT/rosbag)");
  app.add_option("--frame-period-s", options.frame_period_s, "seconds between frames that have no stamp")->check(CLI::PositiveNumber);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  const auto start = std::chrono::steady_clock::now();
  const Capture capture = ReadCapture(capture_folder, {.check_images = false});
  const SceneModel model = ReadSceneModel(std::filesystem::path(out) / "scene_model.json", capture.frames.size());
  const std::filesystem::path folder = bag.empty() ? std::filesystem::path(out) / "rosbag" : std::filesystem::path(bag);
  const McapExportSummary summary = ExportSceneMcap(capture, model, out, LoadObjectModels(capture), folder, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("export-mcap: %zu messages (%zu images, %zu depth maps, %zu cloud points, %zu markers, %zu objects), %.1f MB in %.2f s\n"
              "bag: %s (ros2 bag play %s; Foxglove opens %s)\n",
              summary.messages, summary.images, summary.depth_maps, summary.cloud_points, summary.markers, summary.objects,
              summary.bytes / 1e6, seconds, folder.c_str(), folder.c_str(), summary.file.c_str());
  return 0;
}

}  // namespace mvf::cli
