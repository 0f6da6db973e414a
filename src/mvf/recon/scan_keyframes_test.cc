#include "mvf/recon/scan_keyframes.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Poses along x, `step_m` apart, looking down; `roll_deg` about the optical axis at each.
std::vector<Rigid3d> Line(int n, double step_m, double roll_deg = 0) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond roll(Eigen::AngleAxisd(roll_deg * kDegToRad * i, Eigen::Vector3d::UnitZ()));
    poses.emplace_back(roll, Eigen::Vector3d(step_m * i, 0, 0.5));
  }
  return poses;
}

TEST(SelectScanKeyframes, ThinsAVideoAndKeepsPhotographs) {
  const ScanKeyframeOptions options;  // 1 cm or 2 deg
  // 2.1 mm apart: every fifth frame, the first and the last.
  EXPECT_EQ(SelectScanKeyframes(Line(21, 0.0021), {}, options), (std::vector<int>{0, 5, 10, 15, 20}));
  EXPECT_EQ(SelectScanKeyframes(Line(23, 0.0021), {}, options), (std::vector<int>{0, 5, 10, 15, 20, 22}));
  // Photographs 1.5 cm apart: all of them.
  EXPECT_EQ(SelectScanKeyframes(Line(6, 0.015), {}, options).size(), 6u);
  // A roll about the optical axis sees the same scene: 10 deg a frame adds no keyframe.
  EXPECT_EQ(SelectScanKeyframes(Line(21, 0.0021, 10.0), {}, options), (std::vector<int>{0, 5, 10, 15, 20}));
  ScanKeyframeOptions off;
  off.enabled = false;
  EXPECT_EQ(SelectScanKeyframes(Line(21, 0.0021), {}, off).size(), 21u);
}

TEST(SelectScanKeyframes, PassesOverABlurredFrame) {
  // Frame 5 reaches 1 cm; frames 3 and 4 have moved more than half of it. Frame 5 is blurred and
  // frame 4 is sharpest: the keyframe is 4, and the next is measured from it.
  cv::Mat texture(120, 160, CV_8UC3);
  cv::randu(texture, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<cv::Mat> images(11);
  for (int i = 0; i < 11; ++i) cv::GaussianBlur(texture, images[i], cv::Size(0, 0), i == 4 ? 0.3 : 2.0);
  EXPECT_EQ(SelectScanKeyframes(Line(11, 0.0021), images, ScanKeyframeOptions()), (std::vector<int>{0, 4, 9, 10}));
}

// A sweep of 48 frames 9 mm apart at one height and distance, the look-at jitter smooth along
// it as a video's, keyframes 2 cm apart; the arm's errors independent per frame (harder than a
// real arm's smooth ones: the frames between keyframes cannot be interpolated, only tracked).
TEST(RefineScanKeyframes, FollowsTheFramesBetweenKeyframesAsWellAsTheKeyframesAreRefined) {
  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.num_frames = 48;
  synth.width = 320;
  synth.height = 240;
  synth.min_fx = synth.max_fx = 300;
  synth.supersampling = 1;
  synth.surface_spacing = 0.01;
  synth.path.azimuth_span_deg = 40;
  synth.path.min_elevation_deg = synth.path.max_elevation_deg = 45;
  synth.path.min_distance = synth.path.max_distance = 0.6;
  synth.path.look_at_smooth_frames = 30;
  synth.path.roll_jitter_deg = 1;
  Synthesize(synth, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  const std::vector<cv::Mat> images = ReadCaptureImages(capture);
  const SharedSift sift(images, *PoseRefinerImageSift(BackendChoice(PoseRefiners(), "mvfusion")));
  const std::unique_ptr<PoseRefiner> refiner = PoseRefinerRegistry::Choice(PoseRefiners(), "mvfusion").Make();
  ScanKeyframeOptions options;
  options.min_baseline_m = 0.02;
  options.min_rotation_deg = 4;
  const RefinedPoses refined =
      RefineScanKeyframes(*refiner, {capture, images, &sift, dir.path() / "work", nullptr, {}}, options);

  ASSERT_EQ(refined.world_from_camera.size(), 48u);
  std::vector<Rigid3d> key_poses, key_truth, other_poses, other_truth, other_kinematic;
  int tracked = 0;
  for (int f = 0; f < 48; ++f) {
    const FrameRegistration& frame = refined.frames[f];
    EXPECT_TRUE(frame.registered) << f;
    if (frame.keyframe) {
      key_poses.push_back(refined.world_from_camera[f]);
      key_truth.push_back(truth.world_from_camera[f]);
      continue;
    }
    EXPECT_EQ(refined.depth_ranges[f].second, 0.0) << f;
    tracked += frame.note.rfind("tracked from", 0) == 0;
    other_poses.push_back(refined.world_from_camera[f]);
    other_truth.push_back(truth.world_from_camera[f]);
    other_kinematic.push_back(capture.frames[f].world_from_camera);
  }
  for (const std::vector<int>& observers : refined.visibility.frames) {
    for (const int f : observers) EXPECT_TRUE(refined.frames[f].keyframe) << f;
  }
  EXPECT_GE(key_poses.size(), 8u);
  EXPECT_LE(key_poses.size(), 18u);
  EXPECT_EQ(tracked, static_cast<int>(other_poses.size()));
  // Against the truth, as far off as the keyframes (whose placement in the world frame this short
  // sweep leaves weak, and says so: 17 keyframes on 40 deg of arc), their rotations and their
  // positions relative to each other (aligned) far better than the arm's.
  const CameraErrors keys = EvaluateCameraPoses(key_poses, key_truth);
  const CameraErrors others = EvaluateCameraPoses(other_poses, other_truth);
  const CameraErrors kinematic = EvaluateCameraPoses(other_kinematic, other_truth);
  const auto median = [](const std::vector<double>& values) { return ComputeErrorStats(values).median; };
  std::printf("%s\nmedians, keyframes / the others / their kinematic poses: %.3f / %.3f / %.3f deg, %.2f / %.2f / %.2f "
              "mm; aligned %.3f / %.3f / %.3f deg, %.2f / %.2f / %.2f mm\n",
              refined.summary.c_str(), median(keys.rotation_deg), median(others.rotation_deg),
              median(kinematic.rotation_deg), 1000 * median(keys.translation_m), 1000 * median(others.translation_m),
              1000 * median(kinematic.translation_m), median(keys.aligned_rotation_deg),
              median(others.aligned_rotation_deg), median(kinematic.aligned_rotation_deg),
              1000 * median(keys.aligned_translation_m), 1000 * median(others.aligned_translation_m),
              1000 * median(kinematic.aligned_translation_m));
  EXPECT_LT(median(others.rotation_deg), 1.5 * median(keys.rotation_deg));
  EXPECT_LT(median(others.translation_m), 1.5 * median(keys.translation_m));
  EXPECT_LT(median(others.rotation_deg), 0.5 * median(kinematic.rotation_deg));
  EXPECT_LT(median(others.aligned_translation_m), 0.3 * median(kinematic.aligned_translation_m));
  EXPECT_NE(refined.summary.find("keyframes of 48 frames"), std::string::npos) << refined.summary;
}

}  // namespace
}  // namespace mvf
