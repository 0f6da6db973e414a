#include "mvf/recon/pose_refinement.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

struct Scene {
  std::vector<cv::Mat> images;
  std::vector<Camera> cameras;
  std::vector<Rigid3d> kinematic, truth;
  std::optional<PoseAccuracy> accuracy;  // as the capture states it
  Rigid3d true_camera_from_kinematic_camera;
};

// The capture of `options` (the tests' cheaper rendering), read as the pipeline reads it.
Scene MakeScene(const testing::ScopedTempDir& dir, SynthOptions options) {
  options.supersampling = 1;
  options.surface_spacing = 0.01;
  Synthesize(options, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  Scene scene;
  scene.images = ReadCaptureImages(capture);
  scene.cameras = capture.Cameras();
  scene.kinematic = capture.WorldFromCameras();
  scene.truth = truth.world_from_camera;
  scene.accuracy = capture.pose_accuracy;
  scene.true_camera_from_kinematic_camera = *truth.true_camera_from_kinematic_camera;
  return scene;
}

Scene MakeScene(const testing::ScopedTempDir& dir, int frames, const RigOverlayOptions& rig = {},
                double smooth_noise_frames = 0) {
  SynthOptions options;
  options.num_frames = frames;
  options.rig = rig;
  options.noise.smooth_frames = smooth_noise_frames;
  return MakeScene(dir, options);
}

TEST(RefinePoses, RecoversPosesFromNoisyKinematicPriorsNearTheInformationLimit) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 24);
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  EXPECT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  EXPECT_GT(result.num_tracks, 1000);
  EXPECT_LT(result.final_rms_px, 0.6);
  const CameraErrors before = EvaluateCameraPoses(scene.kinematic, scene.truth);
  const CameraErrors after = EvaluateCameraPoses(result.world_from_camera, scene.truth);
  // The reconstruction's own shape: far below the kinematic noise.
  EXPECT_LT(ComputeErrorStats(after.aligned_rotation_deg).median, 0.06);
  EXPECT_LT(ComputeErrorStats(after.aligned_translation_m).median, 0.001);
  // In the world frame: much better than the input, and near the information limit (the true
  // relative geometry placed by the priors alone, with the hand-eye unknown).
  const CameraErrors limit =
      EvaluateCameraPoses(InformationLimitPoses(scene.truth, scene.kinematic, InformationLimitOptions()), scene.truth);
  const double median_rotation = ComputeErrorStats(after.rotation_deg).median;
  const double median_translation = ComputeErrorStats(after.translation_m).median;
  EXPECT_LT(median_rotation, 0.6 * ComputeErrorStats(before.rotation_deg).median);
  // 1.5x here: 24 frames make the per-scene noise of both numbers large (the benchmark's 60
  // frames are held to 1.25x).
  EXPECT_LT(median_rotation, 1.5 * ComputeErrorStats(limit.rotation_deg).median);
  EXPECT_LT(median_translation, 1.5 * ComputeErrorStats(limit.translation_m).median);
  for (const auto& [near, far] : result.depth_ranges) {
    EXPECT_GT(near, 0.2);
    EXPECT_LT(far, 6.0);  // the room walls are in view
    EXPECT_LT(near, far);
  }
}

// The gripper's fingers in every frame: what of them holds features is found rigid to the camera
// and masked (in every frame), no more than the margin around them is lost to the mask (its cells
// cut to the rig's pixels: 10.7% masked against the fingers' 9.4%), and the poses stay near the
// information limit.
TEST(RefinePoses, MasksTheGripperInView) {
  testing::ScopedTempDir dir;
  RigOverlayOptions rig;
  rig.gripper = rig.cable = true;
  const Scene scene = MakeScene(dir, 16, rig);
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  ASSERT_FALSE(result.camera_masks.Empty());
  const cv::Mat truth = cv::imread((dir.path() / "capture/truth/rig_mask.png").string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat& found = result.camera_masks.capture;
  const double covered = cv::countNonZero(truth & (found == 0)) / static_cast<double>(cv::countNonZero(truth));
  EXPECT_GT(covered, 0.98);
  EXPECT_LT(result.rigid_to_camera_share, 1.3 * cv::countNonZero(truth) / static_cast<double>(truth.total()));
  for (int f : {0, 7, 15}) {
    const cv::Mat frame = result.camera_masks.Frame(f);
    EXPECT_GT(cv::countNonZero(truth & (frame == 0)), 0.8 * cv::countNonZero(truth)) << "frame " << f;
  }
  const CameraErrors after = EvaluateCameraPoses(result.world_from_camera, scene.truth);
  const CameraErrors limit =
      EvaluateCameraPoses(InformationLimitPoses(scene.truth, scene.kinematic, InformationLimitOptions()), scene.truth);
  EXPECT_LT(ComputeErrorStats(after.rotation_deg).median, 1.5 * ComputeErrorStats(limit.rotation_deg).median);
}

TEST(RefinePoses, RefusesImagesThatContradictThePoses) {
  testing::ScopedTempDir dir;
  Scene scene = MakeScene(dir, 8);
  for (cv::Mat& image : scene.images) image = scene.images[0].clone();  // the camera never moved
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  EXPECT_EQ(result.status, PoseRefinementResult::Status::kContradictsPriors);
  EXPECT_NE(result.status_message.find("contradict"), std::string::npos);
  for (std::size_t i = 0; i < scene.kinematic.size(); ++i) {
    EXPECT_THAT(result.world_from_camera[i], testing::Rigid3dNear(scene.kinematic[i], 0, 0));
  }
}

// A constant hand-eye offset beyond the bound that the frames agree on is refused with the bound
// and the value the data asks for (the generated mount is 0.5 deg / 5 mm off); under the default
// bounds the same scene runs, and each registered frame carries its correction.
TEST(RefinePoses, AHandEyeOffsetBeyondItsBoundNamesTheBoundAndTheValueAskedFor) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 8);
  PoseRefinementOptions options;
  options.max_hand_eye_translation_m = 0.001;
  const PoseRefinementResult refused = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, options);
  EXPECT_EQ(refused.status, PoseRefinementResult::Status::kContradictsPriors);
  EXPECT_THAT(refused.status_message, ::testing::HasSubstr("beyond the bound max_hand_eye_translation_m = 0.001"));
  EXPECT_EQ(refused.status_option, "max_hand_eye_translation_m");
  EXPECT_GE(refused.status_option_value, scene.true_camera_from_kinematic_camera.translation.norm());
  EXPECT_LE(refused.status_option_value, 0.02);
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  for (const FrameRegistration& frame : result.frames) {
    ASSERT_TRUE(frame.registered && frame.correction);
    EXPECT_LT(frame.correction->sigmas, 4);  // the generated arm's noise is the stated accuracy
    EXPECT_EQ(frame.suspect, "");
    EXPECT_NEAR(frame.correction->sigmas,
                std::max(frame.correction->rotation_deg / scene.accuracy->rotation_deg,
                         frame.correction->translation_m / scene.accuracy->translation_m), 1e-12);
  }
}

// Priors stated 4x tighter than the arm's true accuracy: the frames whose corrections go beyond
// 4 of those sigmas are flagged suspect, with why.
TEST(RefinePoses, FlagsFramesCorrectedBeyondTheArmsAccuracy) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 8);
  const PoseAccuracy tight{scene.accuracy->rotation_deg / 4, scene.accuracy->translation_m / 4};
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, tight, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  int suspect = 0;
  for (const FrameRegistration& frame : result.frames) {
    if (!frame.registered) continue;
    EXPECT_EQ(!frame.suspect.empty(), frame.correction->sigmas > 4);
    if (!frame.suspect.empty()) {
      ++suspect;
      EXPECT_THAT(frame.suspect, ::testing::HasSubstr("sigmas of the priors"));
    }
  }
  EXPECT_GE(suspect, 2);
  EXPECT_THAT(result.BriefReport(), ::testing::HasSubstr(std::to_string(suspect) + " suspect"));
}

// With a real arm's smooth errors, the relative motions of neighbours are nearly exact: one
// frame's kinematic pose 1 deg off (its correction comes out 2.7 sigmas of the priors: within
// what the absolute test lets pass) changes its motions to both neighbours by 9 times the
// spread of the scan's such changes, and it is flagged.
TEST(RefinePoses, FlagsAFrameWhoseMotionToItsNeighboursTheArmDisagreesWith) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 24, {}, 10);
  std::vector<Rigid3d> kinematic = scene.kinematic;
  kinematic[12] = kinematic[12] * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitX())),
                                          Eigen::Vector3d::Zero());
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, kinematic, scene.accuracy, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  ASSERT_TRUE(result.frames[12].registered);
  EXPECT_LT(result.frames[12].correction->sigmas, 4);
  EXPECT_THAT(result.frames[12].suspect, ::testing::HasSubstr("disagree on its path"));
  for (int f = 0; f < 24; ++f) {
    if (f != 12) {
      EXPECT_EQ(result.frames[f].suspect, "") << "frame " << f;
    }
  }
  // The images put it back where it was.
  EXPECT_THAT(result.world_from_camera[12], testing::Rigid3dNear(scene.truth[12], 0.3, 0.01));
}

// Arm errors smooth over 10 frames of 60: the priors cannot tell the hand-eye offset from where
// the whole scan lies, and the refinement puts this scan 13.6 mm RMS from the truth where the arm
// was 6.6 mm off, every frame's correction within the priors and its motions the arm's. The run
// says so: the placement it predicts is no better than the arm's, and why.
TEST(RefinePoses, SaysWhereSmoothArmErrorsLeaveTheScansPlacementWeak) {
  testing::ScopedTempDir dir;
  SynthOptions options;
  options.seed = 3;
  options.noise.smooth_frames = 10;
  const Scene scene = MakeScene(dir, options);
  const PoseRefinementResult result =
      RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  ASSERT_TRUE(result.placement);
  EXPECT_GT(result.placement->correlation, 0.85);
  EXPECT_LT(result.placement->independent_frames, 5);
  EXPECT_GT(result.placement->median.translation_m, scene.accuracy->translation_m);
  EXPECT_THAT(result.placement_warning, ::testing::HasSubstr("no better than the arm"));
  ASSERT_TRUE(result.frames[30].placement);
  for (const FrameRegistration& frame : result.frames) EXPECT_EQ(frame.suspect, "");
}

// One prior 10 cm off across the line of its neighbours: its matches fail the epipolar band, it
// is resected from matches without the band, and on strong evidence the resection replaces its
// prior (the frame is named). Off along that line, the band lets its matches through and, seen
// from neighbours on one line, the offset is nearly a change of scale: this 8-frame scan cannot
// tell it (docs/architecture.md, Level 1). One 1 deg off (3 sigma) loses most of its matches to
// the band, but is no error either.
TEST(RefinePoses, ResectsAFrameWhosePriorIsTenCentimetresOff) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 8);
  for (int axis = 1; axis < 3; ++axis) {
    std::vector<Rigid3d> kinematic = scene.kinematic;
    kinematic[3].translation[axis] += 0.1;
    const PoseRefinementResult result =
        RefinePoses(scene.images, scene.cameras, kinematic, scene.accuracy, PoseRefinementOptions());
    ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << "axis " << axis << ": " << result.status_message;
    const FrameRegistration& frame = result.frames[3];
    ASSERT_TRUE(frame.registered) << "axis " << axis << ": " << frame.note;
    EXPECT_TRUE(frame.prior_replaced) << "axis " << axis;
    EXPECT_NE(frame.note.find("replaced by a resection"), std::string::npos) << frame.note;
    EXPECT_THAT(result.world_from_camera[3], testing::Rigid3dNear(scene.truth[3], 1.0, 0.015)) << "axis " << axis;
    for (int f = 0; f < 8; ++f) {
      EXPECT_TRUE(result.frames[f].registered) << "axis " << axis << " frame " << f << ": " << result.frames[f].note;
    }
  }
  std::vector<Rigid3d> kinematic = scene.kinematic;
  kinematic[3] = kinematic[3] * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitX())),
                                        Eigen::Vector3d::Zero());
  const PoseRefinementResult result =
      RefinePoses(scene.images, scene.cameras, kinematic, scene.accuracy, PoseRefinementOptions());
  EXPECT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  EXPECT_TRUE(result.frames[3].registered);
  EXPECT_FALSE(result.frames[3].prior_replaced);
}

// Bad frames in a scan are left out and named, at their kinematic poses; the run goes on.
TEST(RefinePoses, LeavesOutABlackFrameAndARepeatedImage) {
  testing::ScopedTempDir dir;
  Scene scene = MakeScene(dir, 12);
  scene.images[2].setTo(cv::Scalar(0, 0, 0));
  scene.images[7] = scene.images[6].clone();
  // As every second frame of a scan (its keyframes, scan_keyframes.h): the notes name frames by
  // their numbers in it.
  std::vector<int> numbers;
  for (int f = 0; f < 12; ++f) numbers.push_back(2 * f);
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy,
                                                  PoseRefinementOptions(), {}, nullptr, cv::Mat(), numbers);
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  for (int f = 0; f < 12; ++f) EXPECT_EQ(result.frames[f].registered, f != 2 && f != 7) << "frame " << f;
  EXPECT_NE(result.frames[2].note.find("only 0 features"), std::string::npos) << result.frames[2].note;
  EXPECT_NE(result.frames[7].note.find("the same image as frame 12"), std::string::npos) << result.frames[7].note;
  EXPECT_THAT(result.world_from_camera[2], testing::Rigid3dNear(scene.kinematic[2], 0, 0));
  EXPECT_THAT(result.world_from_camera[7], testing::Rigid3dNear(scene.kinematic[7], 0, 0));
  EXPECT_EQ(result.observations[2], 0);
  EXPECT_EQ(result.observations[7], 0);
  for (const std::vector<int>& frames : result.visibility.frames) {
    for (const int f : frames) EXPECT_TRUE(f != 2 && f != 7);
  }
}

// Without a stated accuracy, the adjustment runs on wide priors, then again on the spread of its
// corrections: within a factor 1.5 of the true spread of this capture's noise.
TEST(RefinePoses, EstimatesTheArmsAccuracyWhereTheCaptureStatesNone) {
  testing::ScopedTempDir dir;
  const Scene scene = MakeScene(dir, 24);
  const PoseRefinementResult result =
      RefinePoses(scene.images, scene.cameras, scene.kinematic, std::nullopt, PoseRefinementOptions());
  ASSERT_EQ(result.status, PoseRefinementResult::Status::kSuccess) << result.status_message;
  EXPECT_FALSE(result.accuracy_stated);
  ASSERT_TRUE(result.estimated_accuracy);
  const NoiseSpread truth = KinematicNoiseSpread(scene.truth, scene.kinematic, scene.true_camera_from_kinematic_camera);
  EXPECT_GT(result.accuracy.rotation_deg, truth.rotation_deg / 1.5) << result.BriefReport();
  EXPECT_LT(result.accuracy.rotation_deg, truth.rotation_deg * 1.5) << truth.rotation_deg;
  EXPECT_GT(result.accuracy.translation_m, truth.translation_m / 1.5) << truth.translation_m;
  EXPECT_LT(result.accuracy.translation_m, truth.translation_m * 1.5) << truth.translation_m;
  const CameraErrors after = EvaluateCameraPoses(result.world_from_camera, scene.truth);
  EXPECT_LT(ComputeErrorStats(after.aligned_rotation_deg).median, 0.06);
  EXPECT_LT(ComputeErrorStats(after.aligned_translation_m).median, 0.001);
}

TEST(RefinePoses, ReportsTexturelessImages) {
  testing::ScopedTempDir dir;
  Scene scene = MakeScene(dir, 4);
  for (cv::Mat& image : scene.images) image.setTo(cv::Scalar(128, 128, 128));
  const PoseRefinementResult result = RefinePoses(scene.images, scene.cameras, scene.kinematic, scene.accuracy, PoseRefinementOptions());
  EXPECT_EQ(result.status, PoseRefinementResult::Status::kNoTracks);
}

TEST(SelectImagePairs, LinearInFramesAndOnlyOverlappingViews) {
  std::vector<Rigid3d> poses;
  std::vector<Camera> cameras;
  Camera camera = Camera::Pinhole(640, 480, 610);
  for (int i = 0; i < 100; ++i) {
    const double azimuth = 2 * M_PI * i / 100;
    poses.push_back(LookAt({0.5 * std::cos(azimuth), 0.5 * std::sin(azimuth), 0.4}, {0, 0, 0}, Eigen::Vector3d::UnitZ()));
    cameras.push_back(camera);
  }
  PairSelectionOptions options;
  const std::vector<ImagePair> pairs = SelectImagePairs(poses, cameras, options);
  EXPECT_LE(pairs.size(), 100u * options.max_partners);
  EXPECT_GE(pairs.size(), 100u * options.max_partners / 2);
  for (const auto& [i, j, depth] : pairs) {
    EXPECT_LT(i, j);
    EXPECT_GT(depth, 0.3);  // the axes meet at the origin, 0.64 m from every camera
    EXPECT_LT(depth, 0.7);
    const double angle = RotationDistanceDeg(poses[i], poses[j]);
    EXPECT_LT(angle, options.max_view_angle_deg + 1e-9);
  }
}

}  // namespace
}  // namespace mvf
