// Which views multi-view stereo works on: reference views (keyframes by baseline), the source
// views of each (triangulation-angle score over the shared sparse points) and depth ranges from
// the sparse depths.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"

namespace mvf {

// Sparse points with the frames that observe each (from the tracks).
struct SparseVisibility {
  std::vector<Eigen::Vector3f> points;     // world frame
  std::vector<std::vector<int>> frames;    // per point, the frames observing it
};

struct KeyframeOptions {
  // A frame becomes a keyframe when its centre lies this far from the last keyframe's, or its
  // optical axis turned by min_rotation_deg; the first frame always is one. >= 0
  double min_baseline_m = 0.03;
  double min_rotation_deg = 8.0;
  // At most this many keyframes: above it, every k-th of the selection is kept, >= 2.
  int max_keyframes = 30;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(KeyframeOptions);

// Whether pose `b` lies `baseline_m` from `a` or its optical axis has turned `rotation_deg` from
// a's (a roll about the axis alone sees the same scene).
bool MovedFrom(const Rigid3d& a, const Rigid3d& b, double baseline_m, double rotation_deg);

// Keyframe indexes in capture order (at least 2 when there are 2 frames).
std::vector<int> SelectKeyframes(const std::vector<Rigid3d>& world_from_camera, const KeyframeOptions& options);

struct SourceViewOptions {
  // Best-scoring views kept per reference, >= 1 (8 help two-height paths only:
  // docs/decisions/2026-12-22-five-source-views.md).
  int max_source_views = 5;
  double preferred_angle_deg = 5.0;    // colmap2mvsnet: score peak, (0, 90)
  double sigma_below_deg = 1.0;        // score width below and above the peak, > 0
  double sigma_above_deg = 10.0;
  double min_score = 1.0;              // views scoring less are not sources, >= 0
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(SourceViewOptions);

// For `reference`, candidate frames `candidates` (the reference itself is skipped) ranked by the
// colmap2mvsnet score: the sum over the sparse points both observe of
// exp(-(theta - preferred)^2 / (2 sigma^2)), theta the angle between the two viewing rays. Best
// first; those under min_score are left out.
std::vector<int> SelectSourceViews(int reference, const std::vector<int>& candidates,
                                   const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse,
                                   const SourceViewOptions& options);

// Per frame, the (min, max) z-depth of the sparse points it observes: the mean of the nearest 3%
// and of the farthest 10% (colmap2mvsnet); (0, 0) for a frame that observes none.
std::vector<std::pair<double, double>> DepthRangesFromSparsePoints(const std::vector<Rigid3d>& world_from_camera,
                                                                   const SparseVisibility& sparse);

}  // namespace mvf
