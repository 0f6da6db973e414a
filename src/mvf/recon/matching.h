// Image pairs chosen from the kinematic poses, and descriptor matching guided by the epipolar
// geometry of those poses.
#pragma once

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

struct ImagePair {
  int a, b;  // a < b
  // Distance from the nearer camera to the point where the optical axes meet, metres: the
  // depth that the epipolar band of the pair is sized for (pose_refinement.cc).
  double depth_m;
};

// Pairs whose kinematic views overlap: the optical axes meet in front of both cameras at a point
// both see, at most `max_view_angle_deg` apart, with a baseline of at least `min_baseline_m`.
// Each frame keeps its `max_partners` partners with the smallest view angle. Sorted by (a, b).
std::vector<ImagePair> SelectImagePairs(const std::vector<Rigid3d>& world_from_camera,
                                        const std::vector<Camera>& cameras, const PairSelectionOptions& options);

// Level 1's pixel thresholds are stated for a 640x480 image and scale with the image: this is the
// factor, the image diagonal over 800 px.
double ImageScale(const Camera& camera);

struct MatchingOptions {
  double max_ratio = 0.8;           // Lowe's ratio test, (0, 1]
  // Final essential-matrix RANSAC, pixels at 640x480 (ImageScale), (0, 10].
  double ransac_threshold_px = 1.5;
  int min_inliers = 15;              // fewer: the pair gives no matches, >= 8
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(MatchingOptions);

// Matches (index in a, index in b) that lie within `band_px` pixels of b of the epipolar line of
// the given poses (infinity: anywhere) and pass the ratio test, a mutual check and an
// essential-matrix RANSAC. Empty when fewer than `min_inliers` survive. OpenCV's RANSAC seeds
// itself on every call, so the result depends neither on which thread runs it nor on which other
// frames the capture holds.
std::vector<std::pair<int, int>> MatchGuided(const FrameFeatures& a, const FrameFeatures& b,
                                             const Camera& camera_a, const Camera& camera_b,
                                             const Rigid3d& world_from_a, const Rigid3d& world_from_b, double band_px,
                                             const MatchingOptions& options);

}  // namespace mvf
