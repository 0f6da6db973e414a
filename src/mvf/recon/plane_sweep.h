// Multi-view stereo for one reference view: a coarse-to-fine cascade plane sweep (CasMVSNet's
// schedule of hypotheses and intervals) with an occlusion-robust NCC cost.
//
// Why a cascade sweep and not PatchMatch: on two cores every cost evaluation must be a whole-image
// SIMD operation (OpenCV remap and box filters) instead of a per-pixel window loop; the later
// stages sweep per-pixel depth offsets around the upsampled previous estimate, so the matching
// windows follow the surface found so far, slant included (only the first stage's windows are
// fronto-parallel).
// docs/benchmarks.md has the accuracy and time this gives.
//
// Per stage and hypothesis: every source image is warped into the reference view through the
// hypothesised depth of each pixel (cv::remap), the NCC of 7x7 windows comes from window sums,
// and the cost of a pixel is the mean of (1 - NCC) over its best `num_best_views` source views
// (COLMAP's occlusion-robust aggregation). The winner per pixel is refined by a parabola through
// its neighbours' costs. Hypotheses are uniform in inverse depth. When the table plane is known,
// the last stage also tries it at every pixel: its windows are warped through the plane, slant
// included, so the table seen at grazing angles (where the fronto-parallel first stage fails and
// the later stages only search near its answer) gets its depth where the plane's cost wins.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"

namespace mvf {

// One view as the stereo sees it: an undistorted grey image pyramid (level 0 full resolution,
// each level half the previous) with the pinhole camera of each level.
struct StereoView {
  std::vector<cv::Mat> gray;     // CV_32F, intensities in [0, 1]
  std::vector<Camera> cameras;   // no distortion; one per level
  Rigid3d world_from_camera;
};

// Builds the pyramid of `num_levels` levels from an undistorted CV_8UC3 (BGR) image; the
// camera must have no distortion.
StereoView MakeStereoView(const cv::Mat& undistorted_bgr, const Camera& pinhole, const Rigid3d& world_from_camera,
                          int num_levels);

struct PlaneSweepOptions {
  // Hypotheses per stage, coarse to fine; stage s runs at pyramid level (stages - 1 - s).
  std::vector<int> num_hypotheses = {48, 32, 8};
  // Hypothesis spacing per stage in units of the finest spacing; stage 0 spans the depth range.
  std::vector<double> interval_ratios = {4, 2, 1};
  int window_radius = 3;       // NCC windows of (2r+1)^2 pixels, [1, 10]
  int num_best_views = 2;      // cost = mean over the best this many source views, [1, 16]
  double max_cost = 0.5;       // 1 - NCC above this at the end: no depth, (0, 2]
  // Coarse stages: a pixel whose best cost beats that of every hypothesis away from the winner
  // (more than two steps and at least 2 px of disparity in the widest source view) by less than
  // this is ambiguous (repetitive or 1D texture along the epipolar lines) and gets no depth, >= 0.
  double min_uniqueness = 0.02;
  double min_texture = 0.01;   // reference windows with an intensity std below this: no depth, >= 0
  double depth_margin = 0.15;  // the sparse depth range widened by this fraction each way, >= 0
  bool table_hypothesis = true;  // try the table plane (when given) at every pixel of the last stage
  // The plane's cost must be below this (and the sweep's): a plain face of an object matches
  // the table behind it by chance more often than a sweep hypothesis, as nothing confirms it
  // (docs/decisions/2026-12-22-table-hypothesis-cost-cap.md), (0, 2].
  double table_max_cost = 0.1;
  // The geometric-consistency pass (RefineDepthMapGeometric): its hypotheses (at the finest
  // spacing around the first pass's depth, >= 3), the weight of the geometric cost
  // (in units of 1 - NCC at the largest error, >= 0), the error it is capped at (pixels, > 0) and
  // how many of the neighbours' errors it averages (the smallest, [1, 16]).
  int geometric_hypotheses = 5;
  double geometric_weight = 0.5;
  double geometric_max_error_px = 2.0;
  int geometric_views = 2;
  // Whether a pixel whose winner lies at either end of the pass's range (the neighbours agree on a
  // surface beyond it) loses its depth; otherwise it keeps its first one.
  bool geometric_drops_outliers = true;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PlaneSweepOptions);

struct DepthMap {
  cv::Mat depth;  // CV_32F z-depth (metres) at pyramid level 0; 0 = no estimate
  cv::Mat cost;   // CV_32F aggregated 1 - NCC of the estimate (2 where none)
};

// Depth of `reference` from `sources` (at least one) within the sparse depth range
// [min_depth, max_depth] (widened by the margin); `table_plane` (world frame, n.x + d = 0) when
// known. Single-threaded: callers run views in parallel.
DepthMap EstimateDepthMap(const StereoView& reference, const std::vector<const StereoView*>& sources,
                          double min_depth, double max_depth, const PlaneSweepOptions& options,
                          const std::optional<Eigen::Vector4d>& table_plane = std::nullopt);

// A fellow reference view with its first-pass depth (CV_32F z-depth at pyramid level 0, metres,
// 0 = none).
struct DepthNeighbour {
  const StereoView* view;
  const cv::Mat* depth;
};

// The geometric-consistency pass (COLMAP's and ACMM's, docs/references.md), after every view's
// first pass: the last stage of the cascade again around `first_depth`, where each hypothesis's
// cost adds its forward-backward reprojection error through the neighbours' first-pass depth
// maps (the hypothesised point projected into a neighbour, lifted at the neighbour's depth there
// and projected back: the distance from the pixel, capped at geometric_max_error_px, 1 where
// the neighbour has no depth), so that each map moves towards the depths its neighbours agree on.
// No pixel gains a depth. A pixel takes its new winner's depth where that winner's photometric
// cost passes max_cost (the table hypothesis competing as in the last stage) and keeps its first
// depth where it does not; with geometric_drops_outliers it loses it where the winner lies at
// either end of the pass's geometric_hypotheses (the neighbours agree on a surface beyond them).
// Returns `first_depth` unchanged (and no cost) when there are no neighbours.
DepthMap RefineDepthMapGeometric(const StereoView& reference, const std::vector<const StereoView*>& sources,
                                 const cv::Mat& first_depth, const std::vector<DepthNeighbour>& neighbours,
                                 double min_depth, double max_depth, const PlaneSweepOptions& options,
                                 const std::optional<Eigen::Vector4d>& table_plane = std::nullopt);

}  // namespace mvf
