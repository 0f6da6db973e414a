// The table: the dominant plane of the dense cloud that the cameras look down on, and its extent.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/optim/ransac.h"
#include "mvf/util/options.h"

namespace mvf {

struct TablePlane {
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  // (n, d): n.x + d = 0, unit n towards the cameras
  // Frame on the plane: origin at the inliers' centroid, z = n.
  Rigid3d world_from_table;
  // Convex hull of its visible top in the table frame's xy plane (metres, CCW): of the inliers,
  // the part the cameras look at, where a plane's inliers also hold a wall, a counter or a cabinet
  // top at its height elsewhere in the room (parts less than 20 cm apart are one).
  std::vector<Eigen::Vector2d> hull;
  std::size_t num_inliers = 0;

  Eigen::Vector3d normal() const { return plane.head<3>(); }
  // Signed height of a world point above the plane (metres).
  double Height(const Eigen::Vector3d& p_in_world) const { return plane.head<3>().dot(p_in_world) + plane.w(); }
  // True when the point's foot on the plane lies inside the hull grown by `margin` (metres).
  bool OverTable(const Eigen::Vector3d& p_in_world, double margin) const;
};

struct TablePlaneOptions {
  RansacOptions ransac{.inlier_threshold = 0.004, .min_iterations = 50, .max_iterations = 2000};
  int max_sample_points = 60000;   // RANSAC runs on at most this many points (evenly taken), >= 100
  int max_planes = 4;              // planes tried, largest first, until one qualifies, >= 1
  double min_inlier_share = 0.15;  // of the points no earlier plane took, for a plane to count, (0, 1]
  // The cameras must look down on the table: this share of them at least min_camera_height above it.
  double min_camera_share = 0.9;   // (0, 1]
  double min_camera_height = 0.05;  // metres, > 0
  // A plane with more points than this share of its inliers lying 3 inlier thresholds to
  // max_support_depth under it (the side away from the cameras) may not be what the objects stand
  // on (a tilted plane through the table and box tops): the plane of those points, refitted to
  // every point near it, replaces it where it holds at least min_lowered_share of its inliers, at
  // most max_support_rounds times. [0, 1], > 0 (metres), >= 0 (0: never), [0, 1].
  double max_under_share = 0.05;
  double max_support_depth = 0.05;
  int max_support_rounds = 3;
  double min_lowered_share = 0.5;
  // Planes after the largest qualifying one are candidates too (floors, counters, walls the
  // cameras are on one side of) where their largest connected patch of inliers is at least this
  // large (larger than an object that stands on a table) and holds under it at most
  // max_under_share of their inliers, at least max_support_depth from each earlier parallel one; the
  // table is the candidate most cameras' optical axes meet first, within its hull grown by
  // hull_margin_m. >= 0 (m^2), >= 0 (m).
  double min_support_area_m2 = 0.1;
  double hull_margin_m = 0.05;
  // Where the capture states gravity: a plane whose upward normal is farther than this from
  // against it is no table (a wall, a ramp, a cabinet's face). (0, 90]
  double max_tilt_deg = 20;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(TablePlaneOptions);

// The table: among the largest planes (RANSAC, then least squares on their inliers) that the
// cameras look down on, the one their optical axes meet first; nullopt when none qualifies (e.g.
// no plane holds min_inlier_share of the points). The normal is oriented towards the cameras.
// `gravity` (unit, world frame), where the capture states it: only planes within max_tilt_deg of
// level are candidates.
std::optional<TablePlane> EstimateTablePlane(const PointCloud& cloud, const std::vector<Rigid3d>& world_from_camera,
                                             const TablePlaneOptions& options,
                                             const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

// The table of a known `plane` ((n, d), n towards the cameras): its frame and the convex hull of
// its visible top, the part of `cloud`'s points within `threshold` of it that the cameras of
// `world_from_camera` look at (TablePlane::hull).
TablePlane TableOfPlane(const Eigen::Vector4d& plane, const PointCloud& cloud, double threshold,
                        const std::vector<Rigid3d>& world_from_camera);

}  // namespace mvf
