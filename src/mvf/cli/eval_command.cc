#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/eval/point_cloud_metrics.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/scene_model.h"
#include "mvf/util/text_table.h"

namespace mvf::cli {

namespace {

nlohmann::json StatsToJson(const ErrorStats& stats, double scale) {
  return {{"mean", stats.mean * scale}, {"median", stats.median * scale}, {"max", stats.max * scale}};
}

}  // namespace

nlohmann::json EvaluateSceneModel(const std::filesystem::path& capture_folder,
                                  const std::filesystem::path& scene_model_file) {
  const Capture capture = ReadCapture(capture_folder, {.check_images = false});
  const GroundTruth truth = ReadGroundTruth(capture.folder / "groundtruth.json", capture.frames.size());
  const SceneModel model = ReadSceneModel(scene_model_file, capture.frames.size());
  std::vector<Rigid3d> kinematic, estimated;
  for (const CaptureFrame& frame : capture.frames) kinematic.push_back(frame.world_from_camera);
  for (const SceneFrame& frame : model.frames) estimated.push_back(frame.world_from_camera);

  TextTable table({"camera poses (" + std::to_string(capture.frames.size()) + " frames)", "rot mean deg",
                   "rot median", "rot max", "pos mean mm", "pos median", "pos max"});
  nlohmann::json report = {{"frames", capture.frames.size()}};
  auto add = [&](const std::string& label, const std::string& key, const std::vector<double>& rotation,
                 const std::vector<double>& translation) {
    const ErrorStats r = ComputeErrorStats(rotation), t = ComputeErrorStats(translation);
    table.AddRow({label, FormatFixed(r.mean, 3), FormatFixed(r.median, 3), FormatFixed(r.max, 3),
                  FormatFixed(1000 * t.mean, 2), FormatFixed(1000 * t.median, 2), FormatFixed(1000 * t.max, 2)});
    report["cameras"][key] = {{"rotation_deg", StatsToJson(r, 1)}, {"position_mm", StatsToJson(t, 1000)}};
  };
  const CameraErrors input = EvaluateCameraPoses(kinematic, truth.world_from_camera);
  const CameraErrors output = EvaluateCameraPoses(estimated, truth.world_from_camera);
  add("kinematic input (absolute)", "kinematic_absolute", input.rotation_deg, input.translation_m);
  add("scene model (absolute)", "model_absolute", output.rotation_deg, output.translation_m);
  add("scene model (Sim3-aligned)", "model_aligned", output.aligned_rotation_deg, output.aligned_translation_m);
  // The information limits: the true relative geometry placed by the kinematic priors alone.
  for (const bool hand_eye : {true, false}) {
    InformationLimitOptions limit_options;
    limit_options.estimate_hand_eye = hand_eye;
    const CameraErrors limit =
        EvaluateCameraPoses(InformationLimitPoses(truth.world_from_camera, kinematic, limit_options), truth.world_from_camera);
    add(hand_eye ? "information limit (absolute)" : "limit without hand-eye unknown",
        hand_eye ? "limit_absolute" : "limit_without_hand_eye", limit.rotation_deg, limit.translation_m);
  }
  std::printf("%s", table.ToString().c_str());

  // Clouds against the true surface: absolute, and moved by the cameras' similarity alignment
  // (which measures the reconstruction rather than the world-frame limit).
  if (!truth.surface.empty()) {
    const PointCloud surface = ReadPointCloudPly(capture.folder / truth.surface);
    Eigen::AlignedBox3d crop;
    for (const Eigen::Vector3f& p : surface.points) crop.extend(p.cast<double>());
    crop.min() -= Eigen::Vector3d::Constant(0.05);
    crop.max() += Eigen::Vector3d::Constant(0.05);
    const std::vector<double> thresholds = {0.002, 0.005, 0.01, 0.025};
    TextTable clouds({"cloud vs true surface", "tau mm", "precision", "recall", "F-score", "points"});
    for (const auto& [label, file] : {std::pair<std::string, std::string>{"dense cloud", model.point_cloud},
                                      {"sparse points", model.sparse_points}}) {
      if (file.empty()) continue;
      PointCloud cloud = ReadPointCloudPly(scene_model_file.parent_path() / file);
      for (const bool aligned : {false, true}) {
        if (aligned) {
          if (!output.alignment) continue;
          for (Eigen::Vector3f& p : cloud.points) p = (*output.alignment * p.cast<double>()).cast<float>();
        }
        const std::string name = label + (aligned ? " (Sim3-aligned)" : " (absolute)");
        for (const FScore& f : ComputeFScores(cloud, surface, thresholds, crop)) {
          clouds.AddRow({name, FormatFixed(1000 * f.threshold_m, 0), FormatFixed(f.precision, 3), FormatFixed(f.recall, 3),
                         FormatFixed(f.fscore, 3), std::to_string(f.reconstructed_points)});
          report["clouds"][name].push_back({{"threshold_mm", 1000 * f.threshold_m}, {"precision", f.precision},
                                            {"recall", f.recall}, {"fscore", f.fscore}});
        }
      }
    }
    std::printf("\n%s", clouds.ToString().c_str());
  }
  return report;
}

int EvalCommand(int argc, char** argv) {
  CLI::App app("Compare a scene model with the capture's groundtruth.json.", "mvfusion eval");
  std::string capture, out;
  app.add_option("capture", capture, "capture folder (with scene.json and groundtruth.json)")->required();
  app.add_option("output", out, "output folder of `mvfusion run` (with scene_model.json)")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  const nlohmann::json report = EvaluateSceneModel(capture, std::filesystem::path(out) / "scene_model.json");
  WriteJsonAtomically(std::filesystem::path(out) / "eval.json", report);
  std::printf("report: %s\n", (std::filesystem::path(out) / "eval.json").c_str());
  return 0;
}

}  // namespace mvf::cli
