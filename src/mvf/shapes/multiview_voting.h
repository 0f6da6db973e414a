// Level 2, stage 3: instances of many views merged into objects (the paper's MV-PS voting), and
// the majority-voting baseline ("M_s").
//
// Sequential aggregation (kSequential): views in capture order; each instance's points go into a
// voxel grid; an instance joins the object whose voxels already hold the largest share of its
// own (at least min_overlap), else it starts an object (voxels held by another object are left to
// that one); objects seen in fewer than min_views views that lie mostly (nms_overlap) inside the
// instance are pieces of what it sees whole and join that object. After each view, DBSCAN
// (Open3D) over each updated object's voxels drops what is not connected to its main cluster, and
// non-maximum suppression by size drops an object whose voxels lie mostly (nms_overlap) inside a
// larger one (its class votes go to the larger). At the end, objects seen in fewer than
// min_views views and voxels with fewer than min_voxel_votes votes are dropped. The class of an
// object is the score-weighted majority of its instances' classes.
//
// Majority voting (kMajority): every instance point of every view votes its class into its voxel;
// each voxel takes the majority class; objects are the DBSCAN clusters of the voxels of each class.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/point_cloud.h"
#include "mvf/shapes/depth_refinement.h"
#include "mvf/shapes/primitive_segmentation.h"
#include "mvf/util/options.h"

namespace mvf {

// One view's instance as points (world frame) with unit normals (zero where unknown).
struct InstancePoints {
  int view = 0;  // index of the virtual view; instances must be given in increasing view order
  PrimitiveClass label = PrimitiveClass::kCuboid;
  double score = 0;
  std::vector<Eigen::Vector3f> points, normals;
};

// The instance masks of one view as points, through the view's surface, without the pixels
// within `border_px` of each mask's border (ViewSurfaceOptions::border_px).
std::vector<InstancePoints> UnprojectInstances(int view, const ViewSurface& surface,
                                               const std::vector<SegmentedInstance>& instances, int border_px);

enum class VotingMethod { kSequential, kMajority };
MVF_DEFINE_ENUM_NAMES(VotingMethod, {VotingMethod::kSequential, "sequential"}, {VotingMethod::kMajority, "majority"});

struct MultiViewVotingOptions {
  VotingMethod method = VotingMethod::kSequential;
  double voxel_size_m = 0.005;  // > 0
  double min_overlap = 0.3;     // share of an instance's voxels in an object for it to join, (0, 1]
  double dbscan_eps_m = 0.011;  // DBSCAN neighbourhood, > 0
  int dbscan_min_points = 3;    // >= 1
  double nms_overlap = 0.5;     // share of the smaller object's voxels inside the larger, (0, 1]
  int min_views = 3;            // >= 1
  int min_voxel_votes = 2;      // >= 1
  int min_voxels = 40;          // objects with fewer voxels are dropped, >= 1
  double min_view_share = 0.3;  // of the views that see an object, that must have detected it, [0, 1]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(MultiViewVotingOptions);

struct MergedObject {
  PrimitiveClass label = PrimitiveClass::kCuboid;
  double label_share = 0;  // share of the class votes for `label`, (0, 1]
  int views = 0;           // views that contributed an instance (sequential) or a point (majority)
  // Voxel means of the object's points and normals (world frame); normals unit or zero.
  std::vector<Eigen::Vector3d> points, normals;
};

struct MultiViewVotingResult {
  std::vector<MergedObject> objects;
  int num_instances = 0;
  int num_suppressed = 0;  // objects removed by non-maximum suppression
  int num_fragments = 0;   // objects removed by FilterByDetectionShare
  double seconds = 0;
};

// Drops the objects whose views (those that contributed an instance) are fewer than
// min_view_share of the views that see them: views where at least a third of the object's points
// project inside the image within 2% of the view's depth. Returns the number dropped.
int FilterByDetectionShare(const std::vector<VirtualView>& views, double min_view_share,
                           std::vector<MergedObject>* objects);

// Per point of `cloud`, the index of the object whose voxels (voxel_size_m as in the voting that
// made `objects`) hold it, or -1.
std::vector<int> AssignToObjects(const PointCloud& cloud, const std::vector<MergedObject>& objects, double voxel_size_m);

MultiViewVotingResult VoteMultiView(const std::vector<InstancePoints>& instances, const MultiViewVotingOptions& options);

}  // namespace mvf
