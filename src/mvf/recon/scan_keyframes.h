// A scan's keyframes. A video along an arm's sweep holds hundreds of frames a few millimetres
// apart that see the same scene: Level 1 refines the frames the scan needs (its keyframes,
// chosen from the kinematic poses and the images' sharpness) with the chosen pose refiner
// (pose_refiner.h), and follows every other frame from its two neighbouring keyframes. Photographs
// centimetres apart (every generated capture, the Middlebury rings) are all keyframes: nothing
// changes for them.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/pose_refiner.h"
#include "mvf/util/options.h"

namespace mvf {

struct ScanKeyframeOptions {
  bool enabled = true;  // false: every frame is a keyframe
  // A frame is a keyframe when its kinematic centre lies min_baseline_m from the last keyframe's
  // or its optical axis has turned min_rotation_deg from it; the first and the last frame always
  // are. Of the frames since the last keyframe that moved at least half that far, the sharpest
  // (the variance of its Laplacian) is taken: a blurred frame is passed over. The defaults keep
  // every frame of photographs a centimetre or more apart and thin a video
  // (docs/decisions/2026-12-24-scan-keyframes-every-centimetre.md). > 0 each
  double min_baseline_m = 0.01;
  double min_rotation_deg = 2.0;
  // A frame between keyframes: their sparse points (an even share of each keyframe's, at most
  // max_followed_points) are followed into it by pyramidal Lucas-Kanade (OpenCV), kept where the
  // flow back lands within max_flow_error_px of where it started, and its pose is their
  // PnP-RANSAC (geometry/pnp.h, inliers within max_reprojection_px). With fewer than
  // min_tracked_points inliers, or a pose further than max_correction_sigmas of the priors from
  // its kinematic one, its kinematic pose is corrected as its neighbours' were instead (their arm
  // errors interpolated). min_tracked_points >= 6, max_followed_points >= it; the others > 0.
  int max_followed_points = 400;
  int min_tracked_points = 30;
  double max_flow_error_px = 0.5;
  double max_reprojection_px = 2.0;
  double max_correction_sigmas = 6.0;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ScanKeyframeOptions);

// The keyframes of a scan with these kinematic poses, in frame order (every frame when the
// options are disabled or the scan has two frames or fewer). `images` (decoded, in frame order)
// decide between near-equal candidates by sharpness; each is read only when there is a choice.
std::vector<int> SelectScanKeyframes(const std::vector<Rigid3d>& world_from_camera, const std::vector<cv::Mat>& images,
                                     const ScanKeyframeOptions& options);

// A capture reduced to some of its frames, with their decoded images.
struct CaptureSubset {
  Capture capture;
  std::vector<cv::Mat> images;
};

// `capture` (with its decoded `images`, one per frame) with only `frames`, in that order: how a
// pose refiner sees a scan's keyframes.
CaptureSubset KeepFrames(const Capture& capture, const std::vector<cv::Mat>& images, const std::vector<int>& frames);

// `refiner` on the keyframes of `input`'s capture, then every other frame followed from its
// neighbouring keyframes (above), in parallel. The result covers every frame in capture order;
// the frames between keyframes are marked `keyframe = false` with a note (tracked on how many
// points, or interpolated), have no depth range and observe no sparse point, so that the
// stereo and Level 3 use the keyframes alone. The summary says how many of each.
RefinedPoses RefineScanKeyframes(const PoseRefiner& refiner, const PoseRefinerInput& input,
                                 const ScanKeyframeOptions& options);

}  // namespace mvf
