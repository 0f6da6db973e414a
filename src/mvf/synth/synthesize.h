// `mvfusion synth`: a complete capture of a random tabletop with exact ground truth.
//
// Writes, into one folder (built beside it and renamed into place when complete):
//   scene.json, images/NNNNNN.png, models/NAME/...      the capture (what the pipeline reads)
//   groundtruth.json, groundtruth_surface.ply           the truth (eval, tests, benchmarks)
//   truth/depth|instance|class/NNNNNN.png, truth/keypoints.json, truth/synth_options.json,
//   truth/rig_mask.png (where the gripper is, with options.rig.gripper)
// Formats: docs/formats.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/io/capture.h"
#include "mvf/synth/camera_path.h"
#include "mvf/synth/layout.h"
#include "mvf/synth/pose_noise.h"
#include "mvf/synth/rig_overlay.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

// A user mesh to place as a known object.
struct ExternalModelOptions {
  std::string path;         // .obj (with .mtl and texture) or .ply
  double scale = 1.0;       // mesh units to metres, > 0
  std::string name;         // object name; default: the file's stem
  std::string symmetry = "none";  // "none" or "cylindrical"
};
MVF_DECLARE_OPTIONS_JSON(ExternalModelOptions);

struct SensorOptions {
  double noise_sigma = 0.01;  // per-channel Gaussian noise on [0, 1] intensities, [0, 0.2]
  double blur_sigma_px = 0.5;  // Gaussian optical blur, pixels, [0, 3] (0 = none)
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(SensorOptions);

struct SynthOptions {
  std::uint64_t seed = 1;  // everything random derives from it
  int num_frames = 60;     // [1, 2000]
  int width = 640;         // image size, pixels, [64, 4096]
  int height = 480;
  // Intrinsics are drawn near a RealSense D415 colour camera: fx in [min_fx, max_fx] scaled by
  // width / 640, fy within 0.2% of fx, principal point within 4 px of the image centre.
  double min_fx = 600, max_fx = 620;
  // The lens's OpenCV distortion k1, k2, p1, p2, k3 (all zero: none), each in [-1, 1]; the images
  // are rendered through it and scene.json states it (a five-coefficient plumb_bob calibration).
  std::array<double, 5> distortion{};
  int num_known_boxes = 1;  // procedural textured grocery boxes, [0, 10]
  int num_known_cans = 1;   // procedural textured cans, [0, 10]
  int num_known_bottles = 0;  // procedural plain-coloured bottles (revolved profiles), [0, 10]
  int num_known_plain_boxes = 0;  // procedural boxes of one plain colour, [0, 10]
  // The first N known models (in the order above, user meshes last) are placed twice, side by
  // side (at most 1 cm apart), [0, 10].
  int num_known_pairs = 0;
  // scene.json lists one more model that is not on the table: the first plain box (else the
  // first grocery box) 10-15% longer along its longest side, same look, named "<box>Large".
  bool near_size_decoy = false;
  std::vector<ExternalModelOptions> models;  // user meshes, each placed once
  LayoutOptions layout;
  CameraPathOptions path;
  PoseNoiseOptions noise;
  // Write the per-frame noise sigmas as scene.json "pose_accuracy" (the arm's stated
  // accuracy); false: the capture states none and Level 1 estimates it.
  bool state_pose_accuracy = true;
  SensorOptions sensor;
  RigOverlayOptions rig;  // the gripper, a cable, a backdrop, a clock: rigid to the camera
  bool shadows = true;     // cast shadows from the directional light
  int supersampling = 2;   // colour rays per pixel side (anti-aliasing), [1, 4]
  double surface_spacing = 0.002;  // metres between ground-truth surface samples, [0.0005, 0.02]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(SynthOptions);

nlohmann::json SynthOptionsToJson(const SynthOptions& options);
// Fields absent from `json` keep their defaults; unknown keys throw std::runtime_error naming
// them (with `context`, e.g. the config file).
SynthOptions SynthOptionsFromJson(const nlohmann::json& json, const std::string& context);

struct SynthResult {
  int num_frames = 0;
  int num_primitives = 0;  // unknown objects placed
  int num_known = 0;       // known objects placed
  int num_left_out = 0;    // objects that found no free spot
  double layout_s = 0;  // models, layout, textures, acceleration structure
  double render_s = 0;  // rendering, sensor simulation and writing of every frame (parallel)
  double write_s = 0;   // models, scene.json, ground truth, surface samples
  double total_s = 0;
  std::string BriefReport() const;
};

// A small capture that renders in well under a second, for the tests of formats, importers and
// exports: 160x120, one colour ray per pixel, `num_frames` frames, `num_primitives` unknown
// objects beside the default known box and can.
SynthOptions SmallTestCaptureOptions(int num_frames, int num_primitives);

// Generates the capture into `out`. An existing `out` is replaced only with `overwrite`
// (otherwise std::runtime_error); a failure leaves it untouched. Throws std::invalid_argument
// for invalid options and std::runtime_error for I/O problems.
SynthResult Synthesize(const SynthOptions& options, const std::filesystem::path& out, bool overwrite,
                       const ProgressCallback& progress = {});

}  // namespace mvf
