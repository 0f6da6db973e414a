// Level 2, stage 4: solid cylinders and cuboids fitted to the points of one object.
//
// Both fits use the table: objects rest on it, so every solid reaches down to the plane.
// - Upright cylinder: axis = table normal; circle by RANSAC on the side points (normals across
//   the axis), then least squares (Ceres); from above only (no side points), the disc of the top
//   points (radius from their second moment). Height from the table to the top.
// - Free-axis cylinder (lying, or tilted): axis from pairs of side normals (n1 x n2) by RANSAC,
//   then least squares on axis, centre and radius; when the axis lies within
//   lying_max_tilt_deg of the table plane the solid is laid onto the table. Length from the
//   points' extent along the axis.
// - Cuboid: upright (a face on the table); yaw candidates from side normals (their mean modulo
//   90 degrees and single normals, RANSAC style) and the minimum-area rectangle of the footprint;
//   extents from robust quantiles in that frame, from the table to the top; then least squares
//   on yaw, centre, sizes and top (Ceres). A tilted cuboid (a box leaning on another): axes from
//   pairs of orthogonal normals, RANSAC style, extents from quantiles, grown down to the table;
//   it wins where it is tilted at least cuboid_min_tilt_deg and explains clearly more.
// The score of a fit is its inlier ratio: the share of points within inlier_threshold_m of the
// solid's surface.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/primitive.h"
#include "mvf/optim/ransac.h"
#include "mvf/optim/table_plane.h"
#include "mvf/util/options.h"

namespace mvf {

struct PrimitiveFitOptions {
  RansacOptions ransac{.inlier_threshold = 0.003, .min_iterations = 50, .max_iterations = 400};
  double inlier_threshold_m = 0.005;  // surface distance of an inlier for the score, > 0
  double extent_quantile = 0.02;      // extents from the [q, 1 - q] quantiles of the points, [0, 0.2]
  double side_normal_max_cos = 0.5;   // a point is on a side when |n . table normal| is below this, (0, 1)
  double lying_max_tilt_deg = 15;     // a free axis this close to the table plane lies on it, [0, 90]
  double upright_max_tilt_deg = 20;   // a free axis this close to the table normal counts as upright
  // A tilted cuboid (axes from the normals) replaces the upright one when it is tilted at least
  // this much and explains clearly more of the points; 90: cuboids stay upright. [0, 90]
  double cuboid_min_tilt_deg = 5;
  bool least_squares = true;          // refine the RANSAC fit (Ceres, Huber loss)
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PrimitiveFitOptions);

struct PrimitiveFit {
  Primitive shape;
  double inlier_ratio = 0;  // higher is better, [0, 1]
  double rms_m = 0;         // RMS surface distance of the inliers
};

// `points` (world frame) with unit `normals` (one per point, facing away from the object).
// nullopt for fewer than 10 points or a degenerate configuration.
std::optional<PrimitiveFit> FitCylinder(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                        const PrimitiveFitOptions& options);
std::optional<PrimitiveFit> FitCuboid(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                      const PrimitiveFitOptions& options);
std::optional<PrimitiveFit> FitPrimitive(Primitive::Type type, const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                         const PrimitiveFitOptions& options);

// Share of `points` within `threshold` of the solid's surface, and their RMS distance.
std::pair<double, double> SurfaceInliers(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                                         double threshold);

// Share of `points` within `threshold` of the solid's surface whose unit `normals` lie within
// acos(min_cos) of the surface's outward normal there (the gradient of the signed distance):
// a box explains a thin lying cylinder's points within a few mm, but not their normals.
double NormalConsistentShare(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& normals, double threshold, double min_cos);

}  // namespace mvf
