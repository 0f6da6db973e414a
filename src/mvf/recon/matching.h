// Image pairs chosen from the kinematic poses, and descriptor matching guided by the epipolar
// geometry of those poses.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/features.h"
#include "mvf/util/options.h"

namespace mvf {

struct PairSelectionOptions {
  int max_partners = 8;           // pairs per frame (the cost grows linearly with frames), [1, 50]
  double max_view_angle_deg = 40;  // between optical axes, (0, 90]
  double min_baseline_m = 0.01;    // camera centres at least this far apart, >= 0
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PairSelectionOptions);

// Pairs (i < j) whose kinematic views overlap: the optical axes meet in front of both cameras
// at a point both see, at most `max_view_angle_deg` apart, with a baseline of at least
// `min_baseline_m`. Each frame keeps its `max_partners` partners with the smallest view angle.
std::vector<std::pair<int, int>> SelectImagePairs(const std::vector<Rigid3d>& world_from_camera,
                                                  const std::vector<Camera>& cameras,
                                                  const PairSelectionOptions& options);

struct MatchingOptions {
  double max_ratio = 0.8;           // Lowe's ratio test, (0, 1]
  // Candidates lie within this distance of the epipolar line of the kinematic poses. It must
  // cover the pose error: ~10 px per degree at f = 610 px. (0, 200]
  double epipolar_band_px = 12;
  double ransac_threshold_px = 1.5;  // final essential-matrix RANSAC, (0, 10]
  int min_inliers = 15;              // fewer: the pair gives no matches, >= 8
  std::uint64_t seed = 0;            // RANSAC sampling; with `stream`, one sequence per pair
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(MatchingOptions);

// Matches (index in a, index in b) that pass the band, the ratio test, a mutual check and an
// essential-matrix RANSAC. Empty when fewer than `min_inliers` survive. The RANSAC draws from
// (options.seed, stream), so the result does not depend on which thread runs it.
std::vector<std::pair<int, int>> MatchGuided(const FrameFeatures& a, const FrameFeatures& b,
                                             const Camera& camera_a, const Camera& camera_b,
                                             const Rigid3d& world_from_a, const Rigid3d& world_from_b,
                                             const MatchingOptions& options, std::uint64_t stream = 0);

}  // namespace mvf
