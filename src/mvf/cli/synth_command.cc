#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/cli/progress_display.h"
#include "mvf/synth/synthesize.h"

namespace mvf::cli {

namespace {

// Name of a user model when none is given: its folder's name for generic file names such as
// "textured.obj" (HOPE, YCB), else the file's stem.
std::string DefaultModelName(const std::filesystem::path& path) {
  const std::string stem = path.stem().string();
  const std::string folder = path.parent_path().filename().string();
  return (stem == "textured" || stem == "model" || stem == "mesh") && !folder.empty() ? folder : stem;
}

}  // namespace

void AddSynthFlags(CLI::App& app, SynthOptions& options) {
  app.add_option("--seed", options.seed, "random seed; the same seed gives the same capture");
  app.add_option("--frames", options.num_frames, "number of frames")->check(CLI::Range(1, 2000));
  app.add_option("--width", options.width, "image width, pixels");
  app.add_option("--height", options.height, "image height, pixels");
  app.add_option("--primitives", options.layout.num_primitives, "unknown objects (cuboids, cylinders)");
  app.add_option("--real-shapes", options.layout.real_shape_fraction,
                 "share of the unknown objects made as bottles, rounded boxes, tapered cans or leaning boxes (ground truth: "
                 "their best-fitting primitives)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--boxes", options.num_known_boxes, "procedural known grocery boxes");
  app.add_option("--cans", options.num_known_cans, "procedural known cans");
  app.add_option("--bottles", options.num_known_bottles, "procedural known plain-coloured bottles");
  app.add_option("--plain-boxes", options.num_known_plain_boxes, "procedural known boxes of one plain colour");
  app.add_option("--pairs", options.num_known_pairs, "the first N known models are placed twice, side by side");
  app.add_flag("--near-size-decoy", options.near_size_decoy,
               "list one more model, not on the table: the first plain (else grocery) box 10-15% longer");
  AddChoice(app, "--clutter", &options.layout.clutter, "how close the objects stand");
  app.add_option("--path", options.path.type,
                 "camera path: arc, two_heights, spiral, lawnmower, or room (a walk around the table at standing height, "
                 "turning between the table and the walls)")
      ->check(CLI::IsMember({"arc", "two_heights", "spiral", "lawnmower", "room"}));
  app.add_option("--cabinets", options.layout.num_cabinets, "cabinets along the room's walls, as in a kitchen")
      ->check(CLI::Range(0, 12));
  app.add_option("--roll-jitter-deg", options.path.roll_jitter_deg,
                 "roll of the wrist about the optical axis along the path, deg (more makes the hand-eye observable)");
  app.add_option("--look-at-smooth-frames", options.path.look_at_smooth_frames,
                 "the look-at jitter changes smoothly over this many frames, as a video along the sweep does (0: independent)");
  app.add_option("--rotation-noise-deg", options.noise.rotation_sigma_deg, "per-frame pose rotation noise, deg per axis");
  app.add_option("--translation-noise-m", options.noise.translation_sigma_m, "per-frame pose translation noise, m per axis");
  app.add_option("--hand-eye-rotation-deg", options.noise.hand_eye_rotation_deg, "constant hand-eye rotation error, deg");
  app.add_option("--hand-eye-translation-m", options.noise.hand_eye_translation_m, "constant hand-eye translation error, m");
  app.add_option("--smooth-noise-frames", options.noise.smooth_frames,
                 "the pose noise changes smoothly over this many frames, as a real arm's joint errors do (0: independent)");
  app.add_option_function<std::vector<double>>(
         "--distortion",
         [&options](const std::vector<double>& coefficients) {
           if (coefficients.size() != 4 && coefficients.size() != 5) {
             throw CLI::ValidationError("--distortion", "expected k1,k2,p1,p2[,k3]");
           }
           options.distortion = {};
           std::copy(coefficients.begin(), coefficients.end(), options.distortion.begin());
         },
         "the lens's OpenCV distortion k1,k2,p1,p2[,k3]; the images are rendered through it")
      ->delimiter(',');
  app.add_flag("--gripper", options.rig.gripper, "the gripper's two fingers in the lower corners of every frame");
  app.add_flag("--cable", options.rig.cable, "a cable beside the gripper (with --gripper)");
  app.add_option("--backdrop-share", options.rig.backdrop_share,
                 "share of the frames (a run mid-path) whose background is a cloth backdrop that turns with the camera")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--timestamp", options.rig.timestamp, "a clock burnt into the top-left corner of every frame");
  app.add_option("--image-noise", options.sensor.noise_sigma, "sensor noise sigma on [0, 1] intensities");
  app.add_option("--blur-px", options.sensor.blur_sigma_px, "optical blur sigma, pixels");
  app.add_option("--supersampling", options.supersampling, "colour rays per pixel side (anti-aliasing)");
  app.add_flag_function("--no-shadows", [&options](std::int64_t) { options.shadows = false; }, "render without cast shadows");
}

int SynthCommand(int argc, char** argv) {
  SynthOptions options;
  if (const std::optional<nlohmann::json> config = PreloadConfig(argc, argv)) {
    options = SynthOptionsFromJson(*config, "--config");
  }
  CLI::App app("Generate a synthetic tabletop capture with exact ground truth.", "mvfusion synth");
  std::string out;
  bool overwrite = false;
  std::vector<std::string> model_paths;
  std::vector<double> model_scales;
  std::vector<std::string> model_names;
  app.add_option("-o,--out", out, "capture folder to create")->required();
  app.add_flag("--overwrite", overwrite, "replace an existing folder");
  app.add_option("--model", model_paths, "extra known object: a textured .obj or .ply (repeatable)");
  app.add_option("--model-scale", model_scales, "mesh units to metres for each --model, in order (default 1)");
  app.add_option("--model-name", model_names, "name of each --model, in order (default: from the file)");
  AddSynthFlags(app, options);
  CommonFlags common;
  common.Add(app);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  if (model_scales.size() > model_paths.size() || model_names.size() > model_paths.size()) {
    throw std::invalid_argument("more --model-scale or --model-name values than --model files");
  }
  for (std::size_t i = 0; i < model_paths.size(); ++i) {
    ExternalModelOptions model;
    model.path = model_paths[i];
    model.scale = i < model_scales.size() ? model_scales[i] : 1.0;
    model.name = i < model_names.size() ? model_names[i] : DefaultModelName(model_paths[i]);
    options.models.push_back(model);
  }
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("options: " + why);
  common.ApplyThreads();
  ProgressDisplay display;
  const SynthResult result = Synthesize(options, out, overwrite, std::ref(display));
  std::printf("synth: %s\ncapture: %s\n", result.BriefReport().c_str(), out.c_str());
  return 0;
}

}  // namespace mvf::cli
