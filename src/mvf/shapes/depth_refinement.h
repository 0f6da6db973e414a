// Level 2, stage 1: virtual depth maps of the dense cloud, refined for primitive segmentation.
//
// The paper's depth refinement (docs/references.md), with a visibility test added to its denoising:
// the table plane by RANSAC; double thresholding of
// the cloud against it (points in a thin band around the plane are table and are dropped, to be
// replaced by the exact plane; points above a higher threshold are objects; points between the
// two stay only near object points, so object bottoms are not eaten); denoising: a free-space
// test against Level 1's depth maps (an object point that the depth maps of other views see
// through, the nearest surface of the 3x3 pixels around its projection lying behind it, is a
// stereo artefact such as the foreground fattening beside silhouettes: dropped when such views
// are more than a share of the views that see it or its surface), then
// radius outliers; the object points' normals from their neighbourhoods (Open3D);
// projection into each view as a z-buffer with a small splat (the virtual depth map);
// region-connectivity denoising; temporal averaging over neighbouring views; a spatial median
// filter; and the virtual table plane re-introduced where pixels are still missing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/fused_depth_map.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/optim/table_plane.h"
#include "mvf/util/options.h"

namespace mvf {

// A view of the scene as Level 2 sees it: an ideal pinhole camera (the frame's intrinsics, scaled,
// without distortion) at the frame's refined pose.
struct VirtualView {
  int frame = 0;  // capture frame index
  Camera camera;
  Rigid3d world_from_camera;
  cv::Mat raw_depth;  // CV_32F z-depth, metres, 0 = none: the whole cloud projected, nothing else
  cv::Mat depth;      // CV_32F: refined (a copy of raw_depth when refinement is off)
};

struct DepthRefinementOptions {
  TablePlaneOptions table;
  // Double thresholding against the table plane (metres).
  double table_band_m = 0.005;     // |height| below this: table point, dropped, > 0
  double object_height_m = 0.015;  // height above this: object point, >= table_band_m
  double bottom_radius_m = 0.015;  // a point in between stays when an object point is this close, >= 0
  double below_table_m = 0.01;     // points lower than this below the plane are dropped, >= 0
  double table_margin_m = 0.01;    // points whose foot is outside the table's hull grown by this are dropped
  double max_object_height_m = 0.5;  // points higher are dropped, > object_height_m
  // Radius-outlier denoising of the object points: fewer than min_neighbours within radius_m are
  // noise (Open3D). 0 neighbours = off.
  double denoise_radius_m = 0.01;
  int denoise_min_neighbours = 6;
  // The object points' normals again, from the plane through their neighbours within this
  // radius (0: Level 1's normals), >= 0.
  double normal_radius_m = 0.006;
  // Free-space test (needs depth maps; see the header).
  int free_space_views = 12;             // depth maps used, evenly spaced, 0 = no test
  double free_space_tolerance = 0.01;    // relative depth band of a confirmation, > 0
  double max_free_space_share = 0.3;     // of the informative views, above which a point is dropped, (0, 1]
  // Virtual views.
  double image_scale = 0.5;  // of the capture's resolution, (0, 1]
  int max_views = 30;        // evenly spaced over the sequence, >= 1
  // Each point covers a square of half width r = round(splat_radius_m * f / z) pixels, clamped
  // to [1, 5]: about the cloud's point spacing (Level 1 downsamples at 2 mm), so near views get
  // no holes. > 0.
  double splat_radius_m = 0.0015;
  // Refinement of each virtual depth map (false: the raw projection of the whole cloud; the
  // paper's "without DR" ablation).
  bool refine = true;
  double connectivity_relative_depth = 0.02;  // neighbours differing less are connected, > 0
  double min_region_share = 0.0005;  // connected regions smaller than this share of the image are dropped
  int temporal_radius = 2;           // views averaged on each side, >= 0
  double temporal_relative_depth = 0.02;  // values within this of the pixel's own are averaged, > 0
  int median_radius_px = 2;          // median window (2 r + 1)^2 over valid pixels, 0 = none
  bool fill_table = true;            // missing pixels whose ray meets the table get the plane's depth
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(DepthRefinementOptions);

struct DepthRefinementResult {
  std::optional<TablePlane> table;  // nullopt when no table was found (views then empty)
  PointCloud object_cloud;          // the cloud after thresholding and denoising (world frame; normals and colours kept)
  std::vector<VirtualView> views;   // in capture order
  std::size_t num_table_points = 0, num_object_points = 0, num_dropped_points = 0;
  std::size_t num_free_space_points = 0;  // object points the free-space test dropped
  double seconds = 0;
  std::string BriefReport() const;
};

// `cameras` and `world_from_camera` per capture frame (refined poses); `depth_maps` from Level 1
// for the free-space test (empty: no test); `gravity` as the capture states it (nullopt: unknown),
// for the table plane. Views run in parallel.
DepthRefinementResult RefineDepth(const PointCloud& cloud, const std::vector<Camera>& cameras,
                                  const std::vector<Rigid3d>& world_from_camera,
                                  const std::vector<FusedDepthMap>& depth_maps, const DepthRefinementOptions& options,
                                  const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

// Z-buffer projection of `points` (world frame) into a pinhole view, each point a square of
// (2 r + 1)^2 pixels, r = round(splat_radius_m * fx / z) in [1, 5]; CV_32F metres, 0 where
// nothing projects.
cv::Mat ProjectPoints(const std::vector<Eigen::Vector3f>& points, const Camera& camera, const Rigid3d& world_from_camera,
                      double splat_radius_m);

// Back-projects pixel (u, v) of a pinhole view at z-depth `z` into the world frame.
inline Eigen::Vector3d BackProject(const VirtualView& view, int u, int v, double z) {
  const Camera& c = view.camera;
  return view.world_from_camera * Eigen::Vector3d((u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z);
}

}  // namespace mvf
