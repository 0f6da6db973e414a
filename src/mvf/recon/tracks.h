// Feature tracks: matched keypoints of several frames that see one scene point.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"

namespace mvf {

struct Observation {
  int frame;
  int keypoint;
};

struct Track {
  std::vector<Observation> observations;  // at most one per frame, sorted by frame
};

struct PairMatches {
  int frame_a, frame_b;
  std::vector<std::pair<int, int>> matches;  // (keypoint in a, keypoint in b)
};

// Connected components of the match graph (union-find). Where a component holds two keypoints
// of one frame, that frame's observations are dropped from it; what keeps two or more
// observations is a track.
std::vector<Track> BuildTracks(const std::vector<PairMatches>& pairs, const std::vector<int>& keypoints_per_frame);

struct TriangulationOptions {
  double min_angle_deg = 1.0;         // largest angle between two rays of the track, (0, 45]
  double max_reprojection_px = 12.0;  // every observation within this of the point's projection
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(TriangulationOptions);

struct TriangulatedPoint {
  Eigen::Vector3d point;
  std::vector<bool> inliers;  // per observation: kept (reprojects within the threshold)
};

// Least-squares intersection of the observation rays (midpoint method) of one track given the
// camera poses and the observed pixels (distorted, as detected). While an observation reprojects
// farther than the threshold, the worst one is dropped and the point recomputed. nullopt when
// fewer than two observations remain, their rays are too parallel or the point lies behind a
// camera that sees it.
std::optional<TriangulatedPoint> TriangulateTrack(const std::vector<Eigen::Vector2d>& pixels,
                                                  const std::vector<const Camera*>& cameras,
                                                  const std::vector<Rigid3d>& world_from_cameras,
                                                  const TriangulationOptions& options);

}  // namespace mvf
