// Point-pair-feature matching of a known object's mesh to a point cloud with normals: the
// training-free shape detector's candidates (shape_detector.h).
//
// The model's surface is sampled at `sampling` x its diameter; every ordered pair of samples
// (m_r, m_i) is stored under its quantised feature F = (|d|, angle(n_r, d), angle(n_i, d),
// angle(n_r, n_i)), d = m_i - m_r, with the angle alpha_m that turns m_i about the x axis into
// the half-plane y > 0, z = 0 after m_r is moved to the origin and n_r onto x. A scene reference
// point s_r votes, for each scene point s_i within the model's diameter, for every stored pair of
// the same feature, in a (model point, alpha = alpha_m - alpha_s) accumulator; its peak is a pose
// scene_from_model = T_s^-1 Rx(alpha) T_m. Poses of all reference points are clustered (close in
// translation and rotation, symmetric models up to their axis) and the clusters' summed votes rank
// them.
//
// Written here rather than taken from OpenCV's surface_matching (libopencv-contrib-dev): its
// pose averaging returns non-orthonormal rotations and it neither spreads votes over neighbouring
// bins nor knows symmetric objects, and our detector needs only this core (about 200 lines).
// Refinements after Vidal, Mei, Fayolle, A Method for 6D Pose Estimation of Free-Form Rigid
// Objects Using Point Pair Features on Range Data, Sensors 2018: each scene feature also looks up
// the neighbouring distance and angle bins it is within a quarter bin of, and a scene pair votes
// at most once per (model point, alpha) cell however many of those bins lead there.
// Reference: Drost, Ulrich, Navab, Ilic, Model Globally, Match Locally: Efficient and Robust 3D
// Object Recognition, CVPR 2010.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/rigid3d.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct PointPairOptions {
  double sampling = 0.05;  // point spacing and distance step, share of the model's diameter, (0, 0.5]
  int angle_bins = 30;     // quantisation of each angle over [0, pi] and of alpha over 2 pi, [6, 180]
  // A scene feature also looks up the neighbouring bins it is within a quarter bin of (Vidal et
  // al.): robust to noisy normals, up to 16 times the lookups (the same objects at 3x the time:
  // docs/decisions/2026-12-15-point-pair-votes-in-one-bin.md).
  bool spread_votes = false;
  // Pairs of points on one plane (parallel normals, both perpendicular to the line between them)
  // neither stored nor voted with: on a box face every such pair matches every other, so they
  // fill the largest bins with votes that fix no pose (the pairs across faces and edges do).
  bool skip_coplanar_pairs = true;
  int reference_stride = 5;  // every this-th scene point is a reference point, >= 1
  // Poses closer than these form one cluster: share of the diameter, and degrees.
  double cluster_translation = 0.1;  // (0, 1]
  double cluster_rotation_deg = 20;  // (0, 180]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PointPairOptions);

struct PosePeak {
  Rigid3d scene_from_model;
  double votes = 0;  // summed over the cluster's reference points
  int references = 0;  // reference points whose peak fell in the cluster
};

// One known object's point pairs, made once per model (thread-safe to match with afterwards).
class PointPairModel {
 public:
  PointPairModel(const ObjectModel& model, const PointPairOptions& options);

  // The `max_poses` best pose clusters of this model in `points` (scene frame, normals unit and
  // pointing out of the surfaces), which should be sampled about Spacing() apart, best first.
  // Empty when there are too few points to vote.
  std::vector<PosePeak> Match(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                              int max_poses) const;

  double Diameter() const { return diameter_; }
  double Spacing() const { return distance_step_; }
  std::size_t NumPoints() const { return points_.size(); }
  const std::string& Name() const { return name_; }

 private:
  struct Entry {
    int model_point;
    float alpha;
  };
  int Key(int distance_bin, int angle1, int angle2, int angle3) const;

  std::string name_;
  bool symmetric_ = false;
  PointPairOptions options_;
  double diameter_ = 0, distance_step_ = 0;
  Eigen::Vector3d centre_;  // of the mesh's bounding box, where poses are compared
  int distance_bins_ = 0;
  std::vector<Eigen::Vector3f> points_, normals_;
  std::vector<Rigid3d> model_to_local_;  // T_m of each model point
  // Pairs by feature key: entries_[offsets_[k] .. offsets_[k + 1]).
  std::vector<int> offsets_;
  std::vector<Entry> entries_;
};

// Points and normals of `points` averaged per cubic cell of `cell` metres (normals renormalised;
// cells whose normals cancel are dropped), in the order of first appearance.
void VoxelDownsample(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals, double cell,
                     std::vector<Eigen::Vector3f>* out_points, std::vector<Eigen::Vector3f>* out_normals);

}  // namespace mvf
