#include "mvf/recon/tracks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <Eigen/LU>

#include "mvf/util/check.h"
#include "mvf/util/disjoint_sets.h"
#include "mvf/util/options_json.h"

namespace mvf {

std::vector<Track> BuildTracks(const std::vector<PairMatches>& pairs, const std::vector<int>& keypoints_per_frame) {
  std::vector<int> offset(keypoints_per_frame.size() + 1, 0);
  for (std::size_t f = 0; f < keypoints_per_frame.size(); ++f) offset[f + 1] = offset[f] + keypoints_per_frame[f];
  DisjointSets sets(offset.back());
  for (const PairMatches& pair : pairs) {
    for (const auto& [ka, kb] : pair.matches) sets.Union(offset[pair.frame_a] + ka, offset[pair.frame_b] + kb);
  }
  std::unordered_map<int, std::vector<Observation>> components;
  for (std::size_t f = 0; f < keypoints_per_frame.size(); ++f) {
    for (int k = 0; k < keypoints_per_frame[f]; ++k) {
      components[sets.Find(offset[f] + k)].push_back({static_cast<int>(f), k});
    }
  }
  std::vector<Track> tracks;
  for (auto& [root, observations] : components) {
    if (observations.size() < 2) continue;
    std::sort(observations.begin(), observations.end(), [](const Observation& a, const Observation& b) {
      return std::pair(a.frame, a.keypoint) < std::pair(b.frame, b.keypoint);
    });
    // A frame with two keypoints in one component is ambiguous: drop that frame's observations
    // and keep the rest of the track.
    Track track;
    for (std::size_t k = 0; k < observations.size(); ++k) {
      const bool same_as_previous = k > 0 && observations[k - 1].frame == observations[k].frame;
      const bool same_as_next = k + 1 < observations.size() && observations[k + 1].frame == observations[k].frame;
      if (!same_as_previous && !same_as_next) track.observations.push_back(observations[k]);
    }
    if (track.observations.size() >= 2) tracks.push_back(std::move(track));
  }
  // Deterministic order regardless of hashing: by first observation.
  std::sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) {
    return std::pair(a.observations[0].frame, a.observations[0].keypoint) <
           std::pair(b.observations[0].frame, b.observations[0].keypoint);
  });
  return tracks;
}

MVF_DEFINE_OPTIONS_JSON(TriangulationOptions, min_angle_deg, max_reprojection_px)

bool TriangulationOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("min_angle_deg", min_angle_deg, 0.0, 45.0)
      .Greater("max_reprojection_px", max_reprojection_px, 0);
}

std::optional<TriangulatedPoint> TriangulateTrack(const std::vector<Eigen::Vector2d>& pixels,
                                                  const std::vector<const Camera*>& cameras,
                                                  const std::vector<Rigid3d>& world_from_cameras,
                                                  const TriangulationOptions& options) {
  THROW_CHECK(pixels.size() == cameras.size() && pixels.size() == world_from_cameras.size() && pixels.size() >= 2);
  const std::size_t n = pixels.size();
  std::vector<Eigen::Vector3d> directions(n);
  for (std::size_t k = 0; k < n; ++k) {
    directions[k] = (world_from_cameras[k].rotation * cameras[k]->PixelToRay(pixels[k])).normalized();
  }
  TriangulatedPoint result;
  result.inliers.assign(n, true);
  for (std::size_t remaining = n; remaining >= 2; --remaining) {
    // Minimises the sum of squared distances to the rays: sum (I - d d^T) (X - c) = 0.
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double max_angle = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!result.inliers[k]) continue;
      const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - directions[k] * directions[k].transpose();
      a += projector;
      b += projector * world_from_cameras[k].translation;
      for (std::size_t j = k + 1; j < n; ++j) {
        if (result.inliers[j]) {
          max_angle = std::max(max_angle, std::acos(std::clamp(directions[k].dot(directions[j]), -1.0, 1.0)));
        }
      }
    }
    if (max_angle < options.min_angle_deg * M_PI / 180) return std::nullopt;
    result.point = a.fullPivLu().solve(b);
    if (!result.point.allFinite()) return std::nullopt;
    double worst_error = 0;
    std::size_t worst = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!result.inliers[k]) continue;
      const Eigen::Vector3d p = world_from_cameras[k].Inverse() * result.point;
      const double error = p.z() <= 0 ? std::numeric_limits<double>::infinity()
                                      : (cameras[k]->Project(p) - pixels[k]).norm();
      if (error > worst_error) {
        worst_error = error;
        worst = k;
      }
    }
    if (worst_error <= options.max_reprojection_px) return result;
    result.inliers[worst] = false;
  }
  return std::nullopt;
}

}  // namespace mvf
