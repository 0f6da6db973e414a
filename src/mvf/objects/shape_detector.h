// Level 3's shape detector: known objects found by their shape in Level 1's dense cloud and
// confirmed in every fused depth map, for objects with too little texture for the keypoint
// detectors (a plain or banded can, a bottle seen from its plain back). Training-free:
//  1. the cloud's points above the table (Level 2's plane, or one estimated by the caller) are
//     clustered (DBSCAN); a cluster whose height above the table can hold some known object is
//     matched to each such model by point-pair features (point_pair_features.h), keeping the
//     best few poses of every place in the cluster (touching objects share one cluster);
//  2. each of those poses is refined by point-to-plane ICP (Open3D's step) against the cluster;
//  3. each refined pose is verified against every fused depth map: the model's surface samples
//     that face a camera either agree with its depth, are seen through (free space: the object
//     cannot be there) or are hidden by something in front (no evidence); where a sample agrees,
//     the image's colour there is compared with the model's albedo (after a white balance fitted
//     per pose within bounds, and a brightness per sample, for the shading); a pose is kept when
//     enough of its surface agrees in some view (coverage), little of it is seen through or lies
//     under the table, its colours agree, it rests on the table, it explains enough of the
//     cluster's points, and few of the points around it lie off its surface (a model too small
//     for the object it sits in);
//  4. of the kept poses, the best scoring ones win, one object at a time, and a pose whose solid
//     overlaps an earlier one's is dropped; a cluster may hold several objects (touching ones),
//     so a cluster larger than a model gets more poses;
//  5. each winner whose model declares no symmetry is tried at turns about its axes, refined and
//     verified in every view at once: the colours pick the turn its shape leaves open.
// Objects that another detector found (`known`) are verified the same way first (without the
// table test) and those the depth maps contradict are not kept (`confirmed_known`).
// The score (coverage x agreement x colour agreement) decides between similar models (a box of one size and a
// slightly larger one; a can and a bottle): the wrong one leaves surface unconfirmed or is seen
// through.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/fused_depth_map.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/point_pair_features.h"
#include "mvf/objects/pose_fusion.h"
#include "mvf/util/options.h"

namespace mvf {

// One of Level 1's fused depth maps with its frame's camera, refined pose and image.
struct DepthView {
  Camera camera;
  Rigid3d world_from_camera;
  FusedDepthMap map;  // on the camera's (distorted) pixel grid
  cv::Mat image;      // CV_8UC3 BGR, the frame's image; empty: no colour check in this view
};

// What the shape detector reads of the earlier levels.
struct ShapeEvidence {
  const PointCloud* cloud = nullptr;  // Level 1's dense cloud (world frame, with normals)
  // The table (n, d): n.x + d = 0, unit n towards the cameras; zero when none is known.
  Eigen::Vector4d table_plane = Eigen::Vector4d::Zero();
  std::vector<DepthView> views;
  bool Usable() const { return cloud != nullptr && cloud->HasNormals() && table_plane.head<3>().squaredNorm() > 0.5; }
};

struct ShapeDetectorOptions {
  PointPairOptions point_pairs;
  double min_height_m = 0.006;     // cloud points this far above the table are object points, >= 0
  double point_spacing_m = 0.004;  // the object points and the models' surface samples are this far apart, > 0
  double cluster_gap_m = 0.008;    // DBSCAN radius of the clusters, > 0
  // Smaller clusters (after thinning) are noise, and an object must explain as many points
  // (within the depth tolerance of its posed surface), >= 10.
  int min_cluster_points = 150;
  // A model is matched to a cluster whose top is at least this share of the model's smallest
  // extent above the table (a cluster may hold several objects, so no upper bound), (0, 1].
  double min_height_share = 0.5;
  // Pose clusters of point-pair matching refined and verified per place (within half the
  // model's diameter of a stronger pose), [1, 100], and per model-sized part of the cluster (half
  // the model's surface points; at most max_places parts), [1, 100] (3 lost a fifth of the AUC:
  // docs/decisions/2026-12-15-five-poses-per-place.md).
  int poses_per_object = 5;
  int max_places = 12;
  // Poses with fewer votes than this share of their place's strongest are not refined, [0, 1].
  double min_vote_share = 0.3;
  double icp_distance_m = 0.012;  // ICP correspondence distance of the first round (the second halves it), > 0
  int icp_iterations = 20;        // per round, >= 1
  // A surface sample agrees with a depth map within the larger of these (metres, > 0; share of
  // its depth, >= 0).
  double depth_tolerance_m = 0.004;
  double depth_tolerance_share = 0.008;
  // A depth map sees through a sample when its depth is beyond the sample's by this many
  // tolerances, >= 1.
  double see_through_factor = 3;
  // Acceptance: of the surface samples that face a camera with depth there, the share some depth
  // map confirms (coverage); of all such observations, the share that agree rather than see
  // through the model (agreement); and the share of the samples under the table, (0, 1].
  double min_coverage = 0.4;
  double min_agreement = 0.7;
  double min_score = 0.3;  // and their product with the colour agreement, the pose's score, [0, 1]
  double max_below_table = 0.05;
  // Of the agreeing samples' colours, the share within colour_tolerance (the norm of the
  // difference over the observed colour's, after white balance and brightness), (0, 1].
  double min_colour_agreement = 0.5;
  double colour_tolerance = 0.2;  // > 0
  // The white balance's per-channel gains stay within [1 / g, g] of their mean, >= 1: a camera's
  // white balance is off by tens of percent, not enough to turn a red object grey or green.
  double max_white_balance_gain = 1.2;
  // The object rests on the table: its lowest point at most this far above it (metres, >= 0).
  // A smaller model fitted into the top of a larger object floats; a known object stacked on
  // another is left to the keypoint detector.
  double max_lift_m = 0.015;
  // Of the cloud points inside the posed model's box grown by the margin (metres, >= 0), at most
  // this share may lie off its surface (beyond the depth tolerance), (0, 1].
  double max_clutter = 0.35;
  double clutter_margin_m = 0.01;
  int max_icp_points = 700;            // cloud points a pose is refined with (evenly taken), >= 10
  int max_verification_views = 15;     // depth maps a pose is verified in (evenly spread), >= 1
  int max_verification_samples = 1500;  // surface samples verified per pose (evenly taken), >= 100
  double max_overlap = 0.2;          // of two objects whose solids overlap by more (share of volume), the better stays, [0, 1]
  // Each found object whose model has no declared symmetry is tried at turns about its box axes
  // (30 deg, then 10 and 5 deg about the best), each refined and verified in every view: its
  // texture picks the turn its shape leaves open (a labelled can's about its axis).
  bool search_turns = true;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ShapeDetectorOptions);

struct ShapeDetectionResult {
  // Found objects (`score` = coverage x agreement x colour agreement; `views` = depth maps that
  // confirm it), best score first.
  std::vector<FusedObject> objects;
  // Of the `known` objects given, those the depth maps do not contradict (in their order): a
  // known object whose surface the depth maps see through (agreement below min_agreement) or do
  // not confirm (coverage below min_coverage) is a false detection. All of them when the evidence
  // is not usable.
  std::vector<FusedObject> confirmed_known;
  int num_object_points = 0;  // above the table, after thinning
  int num_clusters = 0;
  int num_matched = 0;    // (cluster, model) pairs matched by point pairs
  int num_verified = 0;   // refined poses verified against the depth maps
  double seconds = 0, matching_s = 0;
  double refinement_s = 0;  // ICP and verification (they run together, pose by pose)
  std::string BriefReport() const;
};

// The known objects in `evidence`; the cloud points inside the DOPE cuboids (grown by the
// clutter margin) of the confirmed `known` (objects another detector found, names among
// `models`) are left out, so only the rest of the scene is searched. Returns no objects when the evidence has no
// cloud with normals or no table. Deterministic. Throws std::invalid_argument for invalid
// options.
ShapeDetectionResult DetectObjectsByShape(const ShapeEvidence& evidence, const std::vector<ObjectModel>& models,
                                          const ShapeDetectorOptions& options, const std::vector<FusedObject>& known = {});

}  // namespace mvf
