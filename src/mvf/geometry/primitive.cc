#include "mvf/geometry/primitive.h"

#include <cmath>
#include <limits>

#include "mvf/util/check.h"

namespace mvf {

Primitive Primitive::Cuboid(const Rigid3d& world_from_shape, const Eigen::Vector3d& size) {
  THROW_CHECK((size.array() > 0).all());
  return Primitive{Type::kCuboid, world_from_shape, size};
}

Primitive Primitive::Cylinder(const Rigid3d& world_from_shape, double radius, double height) {
  THROW_CHECK(radius > 0 && height > 0);
  return Primitive{Type::kCylinder, world_from_shape, Eigen::Vector3d(2 * radius, 2 * radius, height)};
}

double Primitive::Volume() const {
  return type == Type::kCuboid ? size.prod() : M_PI * radius() * radius() * height();
}

bool Primitive::Contains(const Eigen::Vector3d& p_in_world) const {
  const Eigen::Vector3d p = world_from_shape.Inverse() * p_in_world;
  if (type == Type::kCuboid) return ((p.cwiseAbs() - 0.5 * size).array() <= 1e-12).all();
  return std::abs(p.z()) <= 0.5 * height() + 1e-12 && p.head<2>().norm() <= radius() + 1e-12;
}

std::vector<Eigen::Vector3d> VolumeSamples(const Primitive& shape, int per_axis) {
  std::vector<Eigen::Vector3d> out;
  const int n = per_axis;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d f((i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5, (k + 0.5) / n - 0.5);
        const Eigen::Vector3d p = shape.world_from_shape * Eigen::Vector3d(f.cwiseProduct(shape.size));
        if (shape.Contains(p)) out.push_back(p);
      }
    }
  }
  return out;
}

double ShareInside(const std::vector<Eigen::Vector3d>& samples, const Primitive& shape) {
  if (samples.empty()) return 0;
  std::size_t inside = 0;
  for (const Eigen::Vector3d& p : samples) inside += shape.Contains(p);
  return static_cast<double>(inside) / samples.size();
}

double ShareInsideGrown(const std::vector<Eigen::Vector3d>& points, const Primitive& shape, double margin) {
  if (points.empty()) return 0;
  const Rigid3d shape_from_world = shape.world_from_shape.Inverse();
  std::size_t inside = 0;
  for (const Eigen::Vector3d& p : points) inside += shape.SignedDistanceInShape(shape_from_world * p) <= margin;
  return static_cast<double>(inside) / points.size();
}

bool OverlapsAny(const Primitive& solid, const std::vector<Primitive>& others, double max_share) {
  if (others.empty()) return false;
  const std::vector<Eigen::Vector3d> samples = VolumeSamples(solid, 6);
  return std::any_of(others.begin(), others.end(), [&](const Primitive& other) { return ShareInside(samples, other) > max_share; });
}

double Primitive::SignedDistance(const Eigen::Vector3d& p_in_world) const {
  return SignedDistanceInShape(world_from_shape.Inverse() * p_in_world);
}

double Primitive::SignedDistanceInShape(const Eigen::Vector3d& p) const {
  if (type == Type::kCuboid) return BoxSignedDistance<double>(p, 0.5 * size);
  return CylinderSignedDistance<double>(p, radius(), 0.5 * height());
}

std::optional<double> Primitive::IntersectRay(const Eigen::Vector3d& origin_in_world,
                                              const Eigen::Vector3d& direction_in_world) const {
  const Rigid3d shape_from_world = world_from_shape.Inverse();
  const Eigen::Vector3d o = shape_from_world * origin_in_world;
  const Eigen::Vector3d d = shape_from_world.rotation * direction_in_world;
  const double inf = std::numeric_limits<double>::infinity();
  // Slab intersection over the constraints of each shape: [t_enter, t_exit].
  double t_enter = -inf, t_exit = inf;
  auto slab = [&](double origin, double direction, double half) {
    if (std::abs(direction) < 1e-300) return std::abs(origin) <= half;
    double t0 = (-half - origin) / direction, t1 = (half - origin) / direction;
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
    return true;
  };
  if (type == Type::kCuboid) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!slab(o[axis], d[axis], 0.5 * size[axis])) return std::nullopt;
    }
  } else {
    if (!slab(o.z(), d.z(), 0.5 * height())) return std::nullopt;
    const double a = d.head<2>().squaredNorm();
    const double b = 2 * o.head<2>().dot(d.head<2>());
    const double c = o.head<2>().squaredNorm() - radius() * radius();
    if (a < 1e-300) {
      if (c > 0) return std::nullopt;
    } else {
      const double discriminant = b * b - 4 * a * c;
      if (discriminant < 0) return std::nullopt;
      const double root = std::sqrt(discriminant);
      t_enter = std::max(t_enter, (-b - root) / (2 * a));
      t_exit = std::min(t_exit, (-b + root) / (2 * a));
    }
  }
  if (t_enter > t_exit || t_exit < 0) return std::nullopt;
  return t_enter >= 0 ? t_enter : t_exit;
}

TriangleMesh Primitive::ToMesh(int cylinder_segments) const {
  TriangleMesh mesh = type == Type::kCuboid ? MakeBoxMesh(size)
                                            : MakeCylinderMesh(radius(), height(), cylinder_segments);
  mesh.Transform(world_from_shape);
  return mesh;
}

std::string_view PrimitiveTypeName(Primitive::Type type) {
  return type == Primitive::Type::kCuboid ? "cuboid" : "cylinder";
}

std::optional<Primitive::Type> ParsePrimitiveType(std::string_view name) {
  if (name == "cuboid") return Primitive::Type::kCuboid;
  if (name == "cylinder") return Primitive::Type::kCylinder;
  return std::nullopt;
}

}  // namespace mvf
