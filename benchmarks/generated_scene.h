// What the pose and dense suites read back from each generated scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/synth/synthesize.h"

namespace mvf::bench {

struct GeneratedScene {
  Capture capture;
  GroundTruth truth;
  std::vector<cv::Mat> images;      // decoded, in frame order
  std::vector<Camera> cameras;      // per frame
  std::vector<Rigid3d> kinematic;   // the kinematic poses
};

// Synthesizes the default scene of `seed` with `frames` frames into `folder` (replacing it) and
// reads it back.
GeneratedScene GenerateScene(std::uint64_t seed, int frames, const std::filesystem::path& folder);

// The same with every option of the generator given.
GeneratedScene GenerateScene(const SynthOptions& options, const std::filesystem::path& folder);

}  // namespace mvf::bench
