// Level 1, part 2: the dense coloured cloud. Keyframes become reference views; each gets a depth
// map from its best source views (the chosen depth estimator, depth_estimator.h) within its sparse
// depth range; the depth maps
// are fused by geometric consistency (depth_fusion.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/depth_estimator.h"
#include "mvf/recon/depth_fusion.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct DenseOptions {
  KeyframeOptions keyframes;
  SourceViewOptions sources;
  BackendChoice stereo{DepthEstimators(), "plane_sweep"};  // the depth estimator (depth_estimator.h)
  FusionOptions fusion;
  int fusion_neighbours = 8;  // reference views each depth map is checked against, >= 1
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(DenseOptions);

struct DenseResult {
  PointCloud cloud;                   // world frame, colours and normals
  std::vector<int> reference_frames;  // frames that got a depth map
  // Per reference frame: the fused depth (CV_32F metres, 0 = none) on the frame's own pixel grid
  // (distorted, like its image).
  std::vector<cv::Mat> depth_maps;
  std::size_t num_consistent_pixels = 0;
  double stereo_s = 0, fusion_s = 0;
  std::string BriefReport() const;
};

// `images` (CV_8UC3 BGR) with their cameras and refined poses, in capture order; `sparse` and
// `depth_ranges` (as DepthRangesFromSparsePoints) from the pose refinement. Frames without a
// depth range are never reference views. Throws std::runtime_error when no reference view has a
// source view (nothing to match).
DenseResult ReconstructDense(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras,
                             const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse,
                             const std::vector<std::pair<double, double>>& depth_ranges, const DenseOptions& options,
                             const ProgressCallback& progress = {});

}  // namespace mvf
