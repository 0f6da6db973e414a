#include "mvf/recon/colmap_backend.h"

#include <gtest/gtest.h>

#include "mvf/eval/camera_errors.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(RefinePosesWithColmap, RegistersEveryFrameInTheWorldFrame) {
  if (!ColmapAvailable()) GTEST_SKIP() << "colmap is not installed (scripts/setup installs it)";
  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.num_frames = 12;
  synth.supersampling = 1;
  synth.surface_spacing = 0.01;
  Synthesize(synth, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  std::vector<std::string> names;
  for (const CaptureFrame& frame : capture.frames) names.push_back(frame.image);
  const std::vector<Rigid3d> kinematic = capture.WorldFromCameras();
  ColmapBackendOptions options;
  options.matcher = ColmapMatcher::kSequential;
  const ColmapBackendResult result =
      RefinePosesWithColmap(capture.folder, names, capture.camera, kinematic, dir.path() / "colmap", options);
  EXPECT_EQ(result.num_registered, 12);
  // COLMAP's plain recipe drifts from the priors (see docs/benchmarks.md); this checks that the
  // realigned result is a sound reconstruction in the world frame, not its accuracy. Its result
  // varies between runs (median aligned rotation 0.57-0.77 deg in five release runs, 1.05 deg in
  // one sanitizer run): a broken reconstruction is off by tens of degrees.
  const CameraErrors after = EvaluateCameraPoses(result.world_from_camera, truth.world_from_camera);
  EXPECT_LT(ComputeErrorStats(after.aligned_rotation_deg).median, 2.0);
  EXPECT_LT(ComputeErrorStats(after.aligned_translation_m).median, 0.01);
  EXPECT_LT(ComputeErrorStats(after.translation_m).median, 0.02);
}

TEST(RefinePosesWithColmap, MissingExecutableIsAClearError) {
  EXPECT_FALSE(ColmapAvailable("/nonexistent/colmap"));
  testing::ScopedTempDir dir;
  ColmapBackendOptions options;
  options.executable = "/nonexistent/colmap";
  Camera camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = camera.fy = 50;
  EXPECT_THAT([&] { RefinePosesWithColmap(dir.path(), {"a.png", "b.png"}, camera, {Rigid3d(), Rigid3d()}, dir.path() / "w", options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("feature_extractor' failed")));
}

}  // namespace
}  // namespace mvf
