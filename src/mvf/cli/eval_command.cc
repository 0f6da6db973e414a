#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/scene_model.h"
#include "mvf/util/text_table.h"

namespace mvf::cli {

namespace {

nlohmann::json StatsToJson(const ErrorStats& stats, double scale) {
  return {{"mean", stats.mean * scale}, {"median", stats.median * scale}, {"max", stats.max * scale}};
}

}  // namespace

// Evaluates `scene_model` against the capture's ground truth; prints the table and returns the
// JSON report (shared with `demo`).
nlohmann::json EvaluateSceneModel(const std::filesystem::path& capture_folder,
                                  const std::filesystem::path& scene_model_file) {
  const Capture capture = ReadCapture(capture_folder, {.check_images = false});
  const GroundTruth truth = ReadGroundTruth(capture.folder / "groundtruth.json", capture.frames.size());
  const SceneModel model = ReadSceneModel(scene_model_file);
  if (model.frames.size() != capture.frames.size()) {
    throw std::runtime_error(scene_model_file.string() + ": frames: has " + std::to_string(model.frames.size()) +
                             " frames but the capture has " + std::to_string(capture.frames.size()));
  }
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
