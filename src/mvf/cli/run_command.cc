#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/cli/progress_display.h"
#include "mvf/scene/pipeline.h"

namespace mvf::cli {

int RunCommand(int argc, char** argv) {
  PipelineOptions options;
  if (const std::optional<nlohmann::json> config = PreloadConfig(argc, argv)) {
    options = PipelineOptionsFromJson(*config, "--config");
  }
  CLI::App app("Run the pipeline on a capture folder and write a scene model.", "mvfusion run");
  std::string capture, out;
  app.add_option("capture", capture, "capture folder (with scene.json)")->required();
  app.add_option("-o,--out", out, "output folder")->required();
  app.add_option("--levels", options.levels, "levels to run, e.g. --levels 1,2 (default 1,2,3)")->delimiter(',');
  app.add_flag("--mesh", options.dense.mesh.enabled,
               "also Level 1's TSDF surface mesh, OUT/mesh.ply (the viewer's surface layer; as dense.mesh.enabled)");
  app.add_flag("--debug", options.debug,
               "also write Level 2's virtual depth maps and instance labels and Level 3's detections to OUT/debug/");
  app.add_option("--objects-by", options.objects.detector,
                 "Level 3: combined (keypoints and shape, default), keypoints (the keypoint detector alone) or shape (the shape detector alone)");
  AddBackendChoice(app, "--detector", &options.objects.detection, "Level 3 keypoint detector");
  std::string detections;
  app.add_option("--detections", detections, "folder of per-frame detection files (with --detector files)");
  std::vector<std::string> dope_weights;
  app.add_option("--dope-weights", dope_weights, "NAME=FILE.pth: DOPE weights of a known object (repeatable)");
  AddBackendChoice(app, "--pose-refiner", &options.pose_refiner, "Level 1 pose refiner (colmap: the COLMAP 3.8 CLI)");
  app.add_option_function<std::string>(
         "--gripper", [&options](const std::string& name) { options.grasps.gripper = MakeGripper(ParseEnum<GripperPreset>(name)); },
         "the parallel-jaw gripper of OUT/grasps.json: " + EnumChoices<GripperPreset>() +
             " (default franka_hand; grasps.gripper in --config sets each dimension)")
      ->check(CLI::IsMember(EnumNameList<GripperPreset>()));
  CommonFlags common;
  common.Add(app);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  nlohmann::json dope = options.objects.detection.Options("dope");
  for (const std::string& entry : dope_weights) {
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == entry.size()) {
      throw std::invalid_argument("--dope-weights: expected NAME=FILE, got '" + entry + "'");
    }
    dope["weights"][entry.substr(0, equals)] = entry.substr(equals + 1);
  }
  if (!dope_weights.empty()) options.objects.detection.SetOptions("dope", dope);
  if (!detections.empty()) options.objects.detection.SetOptions("files", {{"folder", detections}});
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("options: " + why);
  common.ApplyThreads();
  ProgressDisplay display;
  const PipelineResult result = RunPipeline(capture, out, options, std::ref(display));
  std::printf("run: %s\nscene model: %s\n", result.BriefReport().c_str(), (std::filesystem::path(out) / "scene_model.json").c_str());
  return 0;
}

}  // namespace mvf::cli
