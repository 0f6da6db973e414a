#include "generated_scene.h"

#include "mvf/synth/synthesize.h"

namespace mvf::bench {

GeneratedScene GenerateScene(std::uint64_t seed, int frames, const std::filesystem::path& folder) {
  SynthOptions synth;
  synth.seed = seed;
  synth.num_frames = frames;
  return GenerateScene(synth, folder);
}

GeneratedScene GenerateScene(const SynthOptions& synth, const std::filesystem::path& folder) {
  Synthesize(synth, folder, /*overwrite=*/true);
  GeneratedScene scene;
  scene.capture = ReadCapture(folder);
  scene.truth = ReadGroundTruth(folder / "groundtruth.json", scene.capture.frames.size());
  scene.images = ReadCaptureImages(scene.capture);
  scene.cameras = scene.capture.Cameras();
  scene.kinematic = scene.capture.WorldFromCameras();
  return scene;
}

}  // namespace mvf::bench
