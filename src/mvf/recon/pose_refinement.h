// Level 1, part 1: refines the kinematic camera poses by structure from motion anchored on them
// (features, frames screened, pairs from the kinematic poses, matching guided by an epipolar band
// sized from the priors, tracks, triangulation, weak frames resected, two rounds of bundle
// adjustment with kinematic priors and a shared hand-eye offset). A frame that cannot be
// registered reliably is left out and named, never the end of the run.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/geometry/sift.h"
#include "mvf/io/capture.h"
#include "mvf/io/scene_model.h"
#include "mvf/recon/bundle_adjustment.h"
#include "mvf/recon/camera_mask.h"
#include "mvf/recon/features.h"
#include "mvf/recon/matching.h"
#include "mvf/recon/placement_accuracy.h"
#include "mvf/recon/tracks.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

// Frames left out before matching.
struct FrameScreeningOptions {
  // Fewer features than this share of the median frame's: a dark, blurred or bare image. [0, 1)
  double min_feature_share = 0.1;
  // Two consecutive frames whose 64x48 grey thumbnails differ by less than this mean (grey levels
  // of 255) hold the same image; when their kinematic poses are at least min_motion apart (a
  // frame whose timestamp missed the arm's pose), the later one is left out. >= 0 (0: never)
  double max_duplicate_difference = 1.0;
  double min_motion_m = 0.005;     // >= 0
  double min_motion_deg = 0.5;     // >= 0
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(FrameScreeningOptions);

// What a pose from matches without the epipolar band needs before it is trusted.
struct ResectionEvidenceOptions {
  int min_inliers = 40;   // PnP inliers, >= 6
  int min_partners = 2;   // partner frames with at least 8 of them each, >= 1
  // Standard deviation of the inlier pixels along each image axis, over the image's size. [0, 0.5]
  double min_spread = 0.1;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ResectionEvidenceOptions);

MVF_DECLARE_OPTIONS_JSON(PoseAccuracy);

struct PoseRefinementOptions {
  FeatureOptions features;
  CameraMaskOptions camera_mask;  // what moves with the camera (camera_mask.h)
  PairSelectionOptions pairs;
  MatchingOptions matching;
  BundleAdjustmentOptions bundle_adjustment;
  FrameScreeningOptions screening;
  ResectionEvidenceOptions resection;
  // The priors of the first pass where the capture states no accuracy (scene.json pose_accuracy):
  // wide, to cover most arms; the second pass uses the spread of the first pass's corrections.
  // Both > 0.
  PoseAccuracy unstated_accuracy{1.0, 0.01};
  // The epipolar band (and the triangulation tolerance before the adjustment) is this many sigmas
  // of the offset the priors allow in a pair: f sqrt(2 (sigma_r^2 + (sigma_t / depth)^2)), depth
  // where the pair's optical axes meet. > 0
  double band_sigmas = 2.5;
  double min_triangulation_angle_deg = 1.0;  // (0, 45]
  // A frame with fewer observations in the adjustment is left out: so few tracks are more
  // likely chance matches than a view of the scene. Stated at 640x480; a smaller image needs
  // fewer in proportion to its area (features scale with it), a larger one as many. >= 1
  int min_frame_observations = 40;
  // After the first adjustment, observations that reproject farther than this are dropped
  // before the second, pixels at 640x480 (ImageScale), > 0.
  double max_final_reprojection_px = 2.0;
  // A frame whose correction exceeds this many prior sigmas (norm over the axes, rotation or
  // translation) is left out; a hand-eye offset beyond the bounds below means that the images
  // contradict the poses as a whole. > 0
  double max_correction_sigmas = 10.0;
  // Camera mounts are often 5-10 cm and a few degrees from their nominal hand-eye calibration:
  // such an offset, shared by the frames, is estimated and reported; beyond these bounds the run
  // stops and names the bound and the value the data asks for. > 0
  double max_hand_eye_rotation_deg = 5.0;
  double max_hand_eye_translation_m = 0.15;
  // A registered frame whose correction is beyond this many sigmas of the final priors (the norm
  // over the axes against the per-axis sigma, the larger of rotation and translation) is flagged
  // suspect: its images pulled it farther from the arm's pose than the arm's accuracy makes likely
  // (chance: 0.1% a frame at 4), as something that moves with the camera and was not masked does.
  // So is one whose motions to both registered neighbours the refinement changed by more than this
  // many robust spreads of those changes over the scan (pose_refinement.cc, FlagRelativeMotions).
  // > 0
  double suspect_sigmas = 4.0;
  // The run warns that the refined scan's placement in the world frame is weak (the kinematic poses
  // may be as near the truth) where its predicted error per axis (placement_accuracy.h, the median
  // frame) reaches this share of the arm's accuracy, in rotation or translation (the hand-eye
  // offset then stays estimated: docs/decisions/2026-12-24-hand-eye-stays-estimated-where-placement-is-weak.md).
  // > 0
  double max_placement_ratio = 1.0;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PoseRefinementOptions);

struct PoseRefinementResult {
  enum class Status {
    kSuccess,
    kNoTracks,              // nothing matched: poses stay kinematic
    kContradictsPriors,     // images and kinematic poses disagree as a whole: poses stay kinematic
  };
  Status status = Status::kSuccess;
  std::string status_message;  // what went wrong, for users; empty on success
  // Where a failure is a bound of these options that the data exceeds: the option's key within
  // PoseRefinementOptions and the value the data asks for (empty key otherwise), so that the
  // caller can say what to set under its own options key.
  std::string status_option;
  double status_option_value = 0;
  std::vector<Rigid3d> world_from_camera;     // refined, robot world frame (kinematic on failure and where left out)
  Rigid3d kinematic_camera_from_camera;       // estimated hand-eye offset (identity if not estimated)
  std::vector<FrameRegistration> frames;      // per frame: registered or left out, and why
  std::vector<int> observations;              // per frame, in the final adjustment
  // Where each frame sees the scene: the regions found rigid to the camera (camera_mask.h) and
  // the capture's own mask. No feature outside it took part.
  CameraMasks camera_masks;
  double rigid_to_camera_share = 0;  // of the image, found from the features
  PointCloud sparse_points;                   // triangulated tracks, coloured
  SparseVisibility visibility;                // the same points with the frames observing each
  std::vector<std::pair<double, double>> depth_ranges;  // per frame (min, max) z of its points; (0, 0) if none
  PoseAccuracy accuracy;        // the priors of the final adjustment
  bool accuracy_stated = false;  // they came from the capture, not from the corrections
  // The spread of the per-frame corrections of the adjustment on the first priors (per axis,
  // robust); nullopt with fewer than 5 well-observed frames.
  std::optional<PoseAccuracy> estimated_accuracy;
  // How well the priors place the refined poses in the world frame (placement_accuracy.h); nullopt
  // with fewer than 8 frames held by their priors.
  std::optional<PlacementAccuracy> placement;
  // Where that placement is no better than the arm's own (the kinematic poses may be nearer the
  // truth in the world frame than the refined ones), why; empty otherwise.
  std::string placement_warning;
  int num_pairs = 0, num_matched_pairs = 0, num_tracks = 0, num_observations = 0;
  double initial_rms_px = 0, final_rms_px = 0;
  double features_s = 0, matching_s = 0, adjustment_s = 0;
  std::string BriefReport() const;
};

// `images` (CV_8UC3) with their cameras and kinematic poses, in capture order, and the arm's
// stated accuracy (nullopt: estimated). `sift`, when given, holds the images' SIFT passes,
// shared with later stages (its request must cover options.features.Sift()); otherwise each
// image gets a pass of its own. `camera_mask` (CV_8U at the image size, 0 = not the scene: the
// capture's camera.mask), when not empty, is combined with what the features show rigid to the
// camera; it needs frames of one camera. `frame_numbers`, when not empty, are the numbers the
// notes give the frames (a scan's keyframes are refined as a capture of their own,
// scan_keyframes.h: their numbers in the whole scan); empty: their positions.
PoseRefinementResult RefinePoses(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                                 const std::vector<Rigid3d>& kinematic_world_from_camera,
                                 const std::optional<PoseAccuracy>& stated_accuracy,
                                 const PoseRefinementOptions& options, const ProgressCallback& progress = {},
                                 const SharedSift* sift = nullptr, const cv::Mat& camera_mask = cv::Mat(),
                                 const std::vector<int>& frame_numbers = {});

}  // namespace mvf
