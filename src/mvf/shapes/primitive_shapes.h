// Level 2: solid primitives for the unknown objects, from the dense cloud and the refined poses.
//
// Stages (each its own file): depth refinement and virtual depth maps (depth_refinement.h),
// per-view segmentation (primitive_segmentation.h), multi-view voting (multiview_voting.h), and
// fitting (primitive_fitting.h). A merged object is fitted with the solid of its class and with
// the other solid: the other wins where it explains clearly more of all the object's points and
// their normals (the views' class votes can be outnumbered by views that see a can's flat top or
// a bottle from one side). A fit whose inlier ratio is below min_inlier_ratio, or with fewer than
// min_points points, larger than max_size_to_points times its points' bounding box diagonal,
// or thinner than min_size_m, is rejected. Then touching objects: an object whose footprint on
// the table has necks or notches (footprint_split.h; the notch cut only where its one fit was
// rejected or scores under notch_cut_max_score: a well-fitting solid's outline has false notches
// where no view saw it) is split there, and each part again, up to three levels deep. Where the object has a
// solid, the split is kept when every part has one and the parts' solids explain
// (normal-consistent points, as for the type) more than split_margin of the points more than the
// one solid does, or, where they explain the points no worse and the cut is at a neck, when the
// cloud's colours step across every part's border (two boxes side by side whose tops one flat
// solid explains as well); where its fit was rejected (a blob of several objects), the parts
// whose fits are accepted are kept. Then fragments: a solid with most of its
// points (fragment_share) inside a larger solid grown by fragment_margin_m, or on its surface,
// and found by no more views than it, is part of it (a face of a box split off by a crease in
// some views, a bottle's base found twice): its points join the larger one's, which is fitted
// again. Found by more views, it stays, unless the larger one lies mostly inside it too (one
// object found twice): then the larger one joins it. Then pieces: two solids that cannot both be
// objects, as one's volume lies in part (piece_overlap_share) inside the other's (a flat box
// found as two objects whose segments met in its middle), or two cylinders on one axis line with
// one radius, their ends within piece_gap_m (a lying bottle whose middle some views did not see),
// become one solid fitted to both unless the two explain more of their points: by split_margin
// for the overlapping (the split's test the other way round), by the wider piece_margin for a
// cylinder's pieces (solids of a coincident axis and radius are rarely two objects); boxes merely
// side by side are left alone (two of one height are two objects as often as one). Last,
// duplicates: of two solids one of which lies mostly (duplicate_share of its volume) inside the
// other, which no two real objects do, the one fewer views found (on a tie, with fewer points) is
// dropped: one object found twice with its copies a centimetre or two apart, as a noisier cloud's
// two sheets of one surface give (the room of docs/benchmarks.md), which the fragment merge's
// points-inside test misses, nor the pieces' merge where one solid explains the two sheets worse.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/shapes/depth_refinement.h"
#include "mvf/shapes/footprint_split.h"
#include "mvf/shapes/multiview_voting.h"
#include "mvf/shapes/primitive_fitting.h"
#include "mvf/shapes/primitive_segmentation.h"
#include "mvf/shapes/segmenters.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct PrimitiveShapesOptions {
  DepthRefinementOptions refinement;
  PrimitiveSegmenterRegistry::Choice segmentation{PrimitiveSegmenters(), "geometric"};  // the per-view segmenter (segmenters.h)
  MultiViewVotingOptions voting;
  PrimitiveFitOptions fit;
  double min_inlier_ratio = 0.5;  // fits explaining fewer of their points are rejected, [0, 1]
  // So are solids whose largest dimension is more than this many times the diagonal of their
  // points' bounding box, >= 1.
  double max_size_to_points = 2.5;
  // And solids with a dimension under this (a cylinder's diameter or height), metres, >= 0: a
  // patch of an object of which the cameras saw one face (a 4.8 x 0.3 x 3.5 cm sliver of a box at
  // the table's edge), not a solid the cloud measured; its points stay for the grasps' obstacles.
  double min_size_m = 0.01;
  // The other solid replaces the class's when its share of the points that lie on its surface
  // with normals within type_normal_max_deg of its own (NormalConsistentShare) is higher by more
  // than this (1: the class alone decides), [0, 1].
  double type_switch_margin = 0.05;
  double type_normal_max_deg = 25;  // (0, 180]
  // Fit the depth-refined cloud's own points in each object's voxels (with their normals) rather
  // than the virtual depth maps' points, whose splat widens silhouettes. Needs cloud normals.
  bool fit_cloud_points = true;
  int min_points = 50;            // >= 10
  bool split_touching = true;
  FootprintSplitOptions footprint_split;
  double split_margin = 0.02;  // of the object's points, [0, 1]
  // The notch cut (footprint_split.h) also on an object whose solid scores under this (two
  // objects that one solid explains in part; 0: on blobs only), [0, 1]; kept where every part
  // holds at least notch_cut_min_part_share of the points, [0, 1], and the parts' solids explain
  // them better by split_margin (the colour step does not decide it: a tall can's halo cut off
  // at a notch steps in colour too).
  double notch_cut_max_score = 0.95;
  double notch_cut_min_part_share = 0.1;
  // Where the parts' solids explain the points no worse than one solid (within split_margin),
  // the split is kept when the cloud's colours step by this much across every part's border
  // (ColourStep, footprint_split.h: about 1 where one texture runs across); 0: off. >= 0
  // (whole-part colour histograms did not separate: docs/decisions/2026-12-22-colour-step-at-the-border.md)
  double split_min_colour_step = 1.5;
  bool merge_fragments = true;
  double fragment_margin_m = 0.005;  // >= 0
  double fragment_share = 0.7;       // of the smaller solid's points, (0, 1]
  bool merge_pieces = true;
  double piece_gap_m = 0.03;  // between the pieces' ends along their axis, >= 0
  double piece_overlap_share = 0.1;  // of either solid's volume inside the other, (0, 1]
  double piece_margin = 0.1;  // of the points, [0, 1]
  bool drop_duplicates = true;
  double duplicate_share = 0.5;  // of either solid's volume inside the other, (0, 1]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PrimitiveShapesOptions);

struct FittedPrimitive {
  Primitive shape;
  PrimitiveClass label = PrimitiveClass::kCuboid;
  double score = 0;  // the fit's inlier ratio, [0, 1], higher is better
  int views = 0;
  std::vector<Eigen::Vector3d> points;  // the merged region (world frame)
};

struct FitCounts {
  int rejected = 0;  // merged objects whose fit was rejected (and that no split saved)
  int split = 0;     // merged objects split into touching objects
  int absorbed = 0;  // fitted solids merged into a larger one as its fragments
  int pieces = 0;    // cylinders joined to another on its axis as pieces of one
  int duplicates = 0;  // solids dropped as another's duplicate
};

struct PrimitiveShapesResult {
  DepthRefinementResult refinement;                       // table and virtual views
  std::vector<std::vector<SegmentedInstance>> instances;  // per virtual view
  MultiViewVotingResult voting;
  std::vector<FittedPrimitive> primitives;
  FitCounts counts;
  double refinement_s = 0, segmentation_s = 0, voting_s = 0, fitting_s = 0;
  std::string BriefReport() const;
};

// The whole of Level 2. `cameras` and `world_from_camera` per capture frame; `depth_maps` Level 1's
// (for the free-space test; may be empty); `gravity` the capture's (nullopt: unknown). A scene
// without a table plane gives no primitives (logged), not an error.
PrimitiveShapesResult EstimatePrimitiveShapes(const PointCloud& cloud, const std::vector<Camera>& cameras,
                                              const std::vector<Rigid3d>& world_from_camera,
                                              const std::vector<FusedDepthMap>& depth_maps,
                                              const PrimitiveShapesOptions& options,
                                              const ProgressCallback& progress = {},
                                              const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

// The per-view instances of the virtual views (parallel over views), with their points and
// normals in view order; each view's surface is computed once (segmenter.Surface()), for the
// segmenter and for the points.
std::vector<std::vector<SegmentedInstance>> SegmentViews(const std::vector<VirtualView>& views, const TablePlane& table,
                                                         const PrimitiveSegmenter& segmenter,
                                                         std::vector<InstancePoints>* points);

// Fits each merged object with the solid of its class; splits touching objects, rejects and
// merges fragments as described above. `cloud` is the depth refinement's object cloud (for
// fit_cloud_points).
std::vector<FittedPrimitive> FitMergedObjects(const std::vector<MergedObject>& objects, const PointCloud& cloud,
                                              const TablePlane& table, const PrimitiveShapesOptions& options,
                                              FitCounts* counts = nullptr);

// The single-view baseline: every instance of one view fitted on its own (views = 1).
std::vector<FittedPrimitive> FitSingleView(const std::vector<InstancePoints>& view_instances, const TablePlane& table,
                                           const PrimitiveShapesOptions& options);

}  // namespace mvf
