// Level 1, part 2: the dense coloured cloud. Keyframes become reference views; each gets a depth
// map from its best source views (the chosen depth estimator, depth_estimator.h) within its sparse
// depth range (optionally a second pass makes it consistent with its neighbours' maps); the depth maps
// are fused by geometric consistency (depth_fusion.h), and the fused depth maps integrated into a
// surface mesh (surface_mesh.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/fused_depth_map.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/optim/table_plane.h"
#include "mvf/recon/camera_mask.h"
#include "mvf/recon/depth_estimator.h"
#include "mvf/recon/depth_fusion.h"
#include "mvf/recon/surface_mesh.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct DenseOptions {
  KeyframeOptions keyframes;
  SourceViewOptions sources;
  DepthEstimatorRegistry::Choice stereo{DepthEstimators(), "plane_sweep"};  // the depth estimator (depth_estimator.h)
  // After every depth map's first pass, a second that makes each consistent with its
  // geometric_neighbours best-scoring fellow reference views (DepthEstimator::RefineGeometric).
  // Off by default: a more precise cloud, but Level 2 then separates fewer touching objects
  // (docs/decisions/2026-12-22-geometric-consistency-off-by-default.md).
  bool geometric_consistency = false;
  int geometric_neighbours = 4;  // >= 1
  FusionOptions fusion;
  int fusion_neighbours = 8;  // reference views each depth map is checked against, >= 1
  // The stereo's images are halved while their pixels at the reference views' median depth stay
  // at least this many to an edge of the fusion's voxel (fusion.voxel_size_m): depth maps finer
  // than the cloud keeps add time, not detail. 640x480 at half a metre (1.9 pixels to a 2 mm
  // voxel) keeps its resolution, 1280x720 is halved. The depth maps written and handed on are on
  // each frame's own pixel grid all the same. 0 = always the full resolution, >= 0.
  double min_pixels_per_voxel = 1.5;
  SurfaceMeshOptions mesh;
  // The table plane in the sparse points, handed to the depth estimator as a prior. The sparse
  // points hold fewer of the table's than the dense cloud: 15.0% on seed 1 with a gripper in view
  // (2089 of 13937), under the dense cloud's 15%.
  TablePlaneOptions table{.min_inlier_share = 0.1};
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(DenseOptions);

struct DenseResult {
  PointCloud cloud;                   // world frame, colours and normals
  std::optional<Eigen::Vector4d> table_plane;  // the sparse points' table (n.x + d = 0), when found
  std::vector<FusedDepthMap> depth_maps;  // of the frames that got one, in frame order
  SurfaceMesh mesh;  // world frame; empty when options.mesh.enabled is false
  int image_halvings = 0;  // how many times the stereo's images were halved (min_pixels_per_voxel)
  std::size_t num_consistent_pixels = 0;
  double stereo_s = 0, fusion_s = 0, mesh_s = 0;
  std::string BriefReport() const;
};

// `images` (CV_8UC3 BGR) with their cameras and refined poses, in capture order; `sparse` and
// `depth_ranges` (as DepthRangesFromSparsePoints) from the pose refinement. Frames without a
// depth range are never reference views. Where `masks` (the pose refinement's) say a frame does
// not see the scene, its depth map has no depth. `gravity`, where the capture states it, rules out
// tilted planes as the table hypothesis (optim/table_plane.h). Throws std::runtime_error when no
// reference view has a source view (nothing to match).
DenseResult ReconstructDense(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                             const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse,
                             const std::vector<std::pair<double, double>>& depth_ranges, const DenseOptions& options,
                             const ProgressCallback& progress = {}, const CameraMasks& masks = CameraMasks(),
                             const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

}  // namespace mvf
