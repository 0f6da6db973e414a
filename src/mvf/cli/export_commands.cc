// The exporters of a finished run to other tools' formats.
#include <chrono>
#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/export/bop_export.h"
#include "mvf/export/mcap_export.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"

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

int ExportBopCommand(int argc, char** argv) {
  CLI::App app("Write a capture as a BOP scene (models/, test/SCENE/ with scene_camera.json, rgb/ and, from groundtruth.json, "
               "scene_gt.json) and a run's Level 3 poses as a BOP results CSV, so that the BOP toolkit scores them.",
               "mvfusion export-bop");
  std::string capture_folder, dataset, results;
  int scene_id = 1;
  app.add_option("capture", capture_folder, "the capture")->required();
  app.add_option("-o,--out", dataset, "BOP dataset folder to write (models/, test/)")->required();
  app.add_option("--results", results, "a run's output folder: its objects become DATASET/mvfusion_NAME-test.csv");
  app.add_option("--scene-id", scene_id, "the scene's BOP id")->check(CLI::NonNegativeNumber);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  const auto start = std::chrono::steady_clock::now();
  const Capture capture = ReadCapture(capture_folder, {.check_images = false});
  const std::filesystem::path truth_file = std::filesystem::path(capture_folder) / "groundtruth.json";
  std::optional<GroundTruth> truth;
  if (std::filesystem::is_regular_file(truth_file)) truth = ReadGroundTruth(truth_file, capture.frames.size());
  std::optional<SceneModel> model;
  if (!results.empty()) model = ReadSceneModel(std::filesystem::path(results) / "scene_model.json", capture.frames.size());
  // The cameras: the true ones where the capture has them (what the toolkit scores against), else
  // the run's refined ones, else the kinematic ones.
  std::vector<Rigid3d> cameras = capture.WorldFromCameras();
  const char* cameras_from = "kinematic";
  if (truth) {
    cameras = truth->world_from_camera;
    cameras_from = "true";
  } else if (model) {
    for (std::size_t i = 0; i < cameras.size(); ++i) cameras[i] = model->frames[i].world_from_camera;
    cameras_from = "refined";
  }
  // scene_gt.json: the ground truth where the capture has it, else the run's objects.
  std::optional<GroundTruth> placed = truth;
  const char* poses_from = truth ? "ground truth" : "none";
  if (!placed && model) {
    placed.emplace();
    for (const SceneObject& object : model->objects) placed->objects.push_back({object.name, object.world_from_object, 0});
    poses_from = "the run's objects";
  }
  const BopSceneExportSummary summary =
      ExportBopScene(capture, LoadObjectModels(capture), cameras, placed ? &*placed : nullptr, scene_id, dataset);
  std::printf("export-bop: %zu images (%s cameras), %zu models, %zu poses in scene_gt.json (%s)\n", summary.images, cameras_from,
              summary.models, summary.ground_truth_poses, poses_from);
  if (summary.undistorted > 0) {
    std::printf("export-bop: %zu images undistorted onto their cameras' cam_K (BOP's cameras have no distortion)\n",
                summary.undistorted);
  }
  if (model) {
    const std::filesystem::path csv =
        std::filesystem::path(dataset) / ("mvfusion_" + std::filesystem::absolute(dataset).lexically_normal().filename().string() + "-test.csv");
    const std::size_t rows = WriteBopResults(csv, capture, *model, scene_id);
    std::printf("results: %zu rows (%zu objects): %s\n", rows, model->objects.size(), csv.c_str());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("dataset: %s (%.2f s)\n", dataset.c_str(), seconds);
  return 0;
}

}  // namespace mvf::cli
