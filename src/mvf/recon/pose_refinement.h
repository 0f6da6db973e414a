// Level 1, part 1: refines the kinematic camera poses by structure from motion anchored on them
// (features, pairs from the kinematic poses, guided matching, tracks, triangulation, two rounds
// of bundle adjustment with kinematic priors and a shared hand-eye offset).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/geometry/sift.h"
#include "mvf/recon/bundle_adjustment.h"
#include "mvf/recon/features.h"
#include "mvf/recon/matching.h"
#include "mvf/recon/tracks.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct PoseRefinementOptions {
  FeatureOptions features;
  PairSelectionOptions pairs;
  MatchingOptions matching;
  TriangulationOptions triangulation;
  BundleAdjustmentOptions bundle_adjustment;
  // After the first adjustment, observations that reproject farther than this are dropped
  // before the second, pixels, > 0.
  double max_final_reprojection_px = 2.0;
  // Plausibility of the result: a frame whose correction exceeds this many prior sigmas (on its
  // rotation or its translation) is implausible; when more than 10% of the frames are, or the
  // hand-eye offset exceeds the bounds below, the images contradict the poses. > 0
  double max_correction_sigmas = 10.0;
  double max_hand_eye_rotation_deg = 5.0;    // > 0
  double max_hand_eye_translation_m = 0.05;  // > 0
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PoseRefinementOptions);

struct PoseRefinementResult {
  enum class Status {
    kSuccess,
    kNoTracks,              // nothing matched: poses stay kinematic
    kContradictsPriors,     // images and kinematic poses disagree far beyond the priors: poses stay kinematic
  };
  Status status = Status::kSuccess;
  std::string status_message;  // what went wrong, for users; empty on success
  std::vector<Rigid3d> world_from_camera;     // refined, robot world frame (kinematic on failure)
  Rigid3d kinematic_camera_from_camera;       // estimated hand-eye offset (identity if not estimated)
  PointCloud sparse_points;                   // triangulated tracks, coloured
  SparseVisibility visibility;                // the same points with the frames observing each
  std::vector<std::pair<double, double>> depth_ranges;  // per frame (min, max) z of its points; (0, 0) if none
  // Frames no track reaches and that overlap no other image well enough (matched without the
  // epipolar band they match nothing that resects them far from their prior; where they do,
  // refinement fails with kContradictsPriors): their poses stay kinematic, unchecked.
  std::vector<int> unobserved_frames;
  int num_pairs = 0, num_matched_pairs = 0, num_tracks = 0, num_observations = 0;
  double initial_rms_px = 0, final_rms_px = 0;
  double features_s = 0, matching_s = 0, adjustment_s = 0;
  std::string BriefReport() const;
};

// `images` (CV_8UC3) with their cameras and kinematic poses, in capture order. `sift`, when
// given, holds the images' SIFT passes, shared with later stages (its request must cover
// options.features.Sift()); otherwise each image gets a pass of its own.
PoseRefinementResult RefinePoses(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                                 const std::vector<Rigid3d>& kinematic_world_from_camera,
                                 const PoseRefinementOptions& options, const ProgressCallback& progress = {},
                                 const SharedSift* sift = nullptr);

}  // namespace mvf
