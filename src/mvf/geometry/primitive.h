// Solid primitive shapes: the unknown objects of Level 2 and the ground truth that scores them.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

// A cuboid has its frame origin at its centre and edges along x, y, z; a cylinder has its origin
// at its centre and its axis along z.
struct Primitive {
  enum class Type { kCuboid, kCylinder };

  Type type = Type::kCuboid;
  Rigid3d world_from_shape;
  // Cuboid: edge lengths along x, y, z. Cylinder: (2 r, 2 r, height).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();

  static Primitive Cuboid(const Rigid3d& world_from_shape, const Eigen::Vector3d& size);
  static Primitive Cylinder(const Rigid3d& world_from_shape, double radius, double height);

  double radius() const { return 0.5 * size.x(); }
  double height() const { return size.z(); }
  double Volume() const;
  // True when a point given in the world frame lies inside the solid (boundary included).
  bool Contains(const Eigen::Vector3d& p_in_world) const;
  // Signed distance of a world point to the surface: negative inside, positive outside (metres).
  double SignedDistance(const Eigen::Vector3d& p_in_world) const;
  // The same for a point given in the shape's frame (for loops that transform once).
  double SignedDistanceInShape(const Eigen::Vector3d& p_in_shape) const;
  // Distance along the ray to the first surface hit, or nullopt. `direction` needs no
  // normalisation: the result is in units of `direction`.
  std::optional<double> IntersectRay(const Eigen::Vector3d& origin_in_world,
                                     const Eigen::Vector3d& direction_in_world) const;
  // The surface as a mesh in the world frame.
  TriangleMesh ToMesh(int cylinder_segments = 64) const;
};

// The solid's points on a cell-centred `per_axis`^3 grid over its box (world frame): all of a
// cuboid's, the cylinder's round only. For overlaps of solids by volume.
std::vector<Eigen::Vector3d> VolumeSamples(const Primitive& shape, int per_axis);

// Share of `samples` inside `shape` (0 for none).
double ShareInside(const std::vector<Eigen::Vector3d>& samples, const Primitive& shape);
// Share of `points` (world frame) inside `shape` grown by `margin` metres, so also those on its
// surface (0 for none).
double ShareInsideGrown(const std::vector<Eigen::Vector3d>& points, const Primitive& shape, double margin);

// True when more than `max_share` of `solid`'s volume (VolumeSamples, 6 per axis) lies inside
// one of `others`: for keeping the better of solids that cannot interpenetrate.
bool OverlapsAny(const Primitive& solid, const std::vector<Primitive>& others, double max_share);

// Signed distance of `p` (shape frame) to the surface of a box with half extents `half`, or of a
// cylinder with axis z: negative inside. Templated for automatic differentiation.
template <typename T>
T BoxSignedDistance(const Eigen::Matrix<T, 3, 1>& p, const Eigen::Matrix<T, 3, 1>& half) {
  using std::abs;
  using std::sqrt;
  const Eigen::Matrix<T, 3, 1> q(abs(p.x()) - half.x(), abs(p.y()) - half.y(), abs(p.z()) - half.z());
  T outside_sq(0.0);
  T inside = q.x();
  for (int i = 0; i < 3; ++i) {
    if (q[i] > T(0.0)) outside_sq += q[i] * q[i];
    if (q[i] > inside) inside = q[i];
  }
  return outside_sq > T(0.0) ? sqrt(outside_sq) : inside;
}

template <typename T>
T CylinderSignedDistance(const Eigen::Matrix<T, 3, 1>& p, const T& radius, const T& half_height) {
  using std::abs;
  using std::sqrt;
  const T radial_sq = p.x() * p.x() + p.y() * p.y();
  // The radial distance, kept differentiable on the axis.
  const T radial = radial_sq > T(1e-18) ? sqrt(radial_sq) : T(0.0);
  const T dr = radial - radius, dz = abs(p.z()) - half_height;
  if (dr > T(0.0) && dz > T(0.0)) return sqrt(dr * dr + dz * dz);
  if (dr > T(0.0)) return dr;
  if (dz > T(0.0)) return dz;
  return dr > dz ? dr : dz;
}

std::string_view PrimitiveTypeName(Primitive::Type type);
// Parses "cuboid" or "cylinder".
std::optional<Primitive::Type> ParsePrimitiveType(std::string_view name);

}  // namespace mvf
