// Solid primitive shapes: the unknown objects of Level 2 and the ground truth that scores them.
#pragma once

#include <optional>
#include <string>
#include <string_view>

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
  // Distance along the ray to the first surface hit, or nullopt. `direction` needs no
  // normalisation: the result is in units of `direction`.
  std::optional<double> IntersectRay(const Eigen::Vector3d& origin_in_world,
                                     const Eigen::Vector3d& direction_in_world) const;
  // The surface as a mesh in the world frame.
  TriangleMesh ToMesh(int cylinder_segments = 64) const;
};

std::string_view PrimitiveTypeName(Primitive::Type type);
// Parses "cuboid" or "cylinder".
std::optional<Primitive::Type> ParsePrimitiveType(std::string_view name);

}  // namespace mvf
