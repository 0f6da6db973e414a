#include "mvf/synth/layout.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include "mvf/synth/camera_path.h"
#include "mvf/synth/known_objects.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

struct ClutterParameters {
  double min_gap, max_gap;     // metres between footprints
  double area_half_x, area_half_y;  // placement area around the table centre
};

ClutterParameters ParametersOf(Clutter clutter) {
  switch (clutter) {
    case Clutter::kSparse: return {0.06, 0.12, 0.38, 0.28};
    case Clutter::kDefault: return {0.015, 0.05, 0.3, 0.22};
    case Clutter::kTouching: return {0.0005, 0.002, 0.22, 0.17};
  }
  return {};
}

std::vector<Eigen::Vector2d> ConvexHullXy(const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point2f> xy;
  for (const Eigen::Vector3d& p : points) xy.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  std::vector<cv::Point2f> hull;
  cv::convexHull(xy, hull, /*clockwise=*/false);
  std::vector<Eigen::Vector2d> polygon;
  for (const cv::Point2f& p : hull) polygon.emplace_back(p.x, p.y);
  // OpenCV's "counter-clockwise" is in image axes (y down); make it CCW in world xy.
  double area = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  if (area < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

// A shape to place: its vertices in the object frame after the resting rotation (z up), centred
// so that x, y = 0 is the footprint centre and z = 0 the bottom.
struct Candidate {
  Rigid3d rest;  // object frame -> resting frame
  std::vector<Eigen::Vector3d> points_in_rest;  // hull samples used for the footprint
  double bottom_in_rest = 0;  // exact z of the lowest point in the resting frame
};

// Rotations that put each face of an axis-aligned box of `size` down, with the probability of a
// face proportional to its area; tall unstable poses (height > 3 x narrow base side) are skipped.
Eigen::Quaterniond StableBoxRotation(const Eigen::Vector3d& size, Rng& rng) {
  const Eigen::Quaterniond options[3] = {
      Eigen::Quaterniond::Identity(),                                          // z up
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())),  // y up
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))};  // x up
  double weights[3];
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d extent = (options[k].toRotationMatrix() * size).cwiseAbs();
    const double base = std::min(extent.x(), extent.y());
    weights[k] = extent.z() > 3 * base ? 0.0 : extent.x() * extent.y();
  }
  double total = weights[0] + weights[1] + weights[2];
  if (total <= 0) return options[0];
  double pick = rng.Uniform(0, total);
  for (int k = 0; k < 3; ++k) {
    if ((pick -= weights[k]) <= 0) {
      // Upside-down variants look the same geometrically but differ for textured objects.
      const Eigen::Quaterniond flip(Eigen::AngleAxisd(rng.Bernoulli(0.5) ? M_PI : 0, Eigen::Vector3d::UnitX()));
      return options[k] * flip;
    }
  }
  return options[0];
}

std::vector<Eigen::Vector3d> BoxCorners(const Eigen::Vector3d& size) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                         (i & 4 ? 0.5 : -0.5) * size.z());
  }
  return corners;
}

std::vector<Eigen::Vector3d> CylinderRim(double radius, double height) {
  std::vector<Eigen::Vector3d> rim;
  constexpr int kSides = 32;
  const double r = radius / std::cos(M_PI / kSides);  // circumscribed polygon
  for (int i = 0; i < kSides; ++i) {
    const double phi = 2 * M_PI * i / kSides;
    for (double z : {-0.5 * height, 0.5 * height}) rim.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return rim;
}

// A random PS-CNN-like box in its own frame (docs/references.md size families).
Primitive RandomCuboid(Rng& rng) {
  const Eigen::Vector3d base = rng.Bernoulli(0.5) ? Eigen::Vector3d(0.019, 0.184, 0.12)
                                                  : Eigen::Vector3d(0.04, 0.11, 0.064);
  Eigen::Vector3d size = base * rng.Uniform(0.6, 1.4);
  for (int k = 0; k < 3; ++k) size[k] *= rng.Uniform(0.85, 1.15);
  // The thin slab family is at least 2.5 cm thick so that it can stand and be seen.
  size = size.cwiseMax(0.025);
  return Primitive::Cuboid({}, size);
}

// A random PS-CNN-like primitive in its own frame.
Primitive RandomPrimitive(const LayoutOptions& options, Rng& rng) {
  if (rng.Bernoulli(options.cylinder_fraction)) {
    double radius, height;
    if (rng.Bernoulli(0.5)) {
      radius = rng.Uniform(0.022, 0.062);
      height = 2.45 * radius;
    } else {
      radius = rng.Uniform(0.015, 0.04);
      height = 5 * radius;
    }
    return Primitive::Cylinder({}, radius, height * rng.Uniform(0.85, 1.15));
  }
  return RandomCuboid(rng);
}

// An unknown object of `shape` (not kPrimitive): its surface in the object frame and the
// primitive that fits it best there (layout.h).
struct RealShape {
  Primitive primitive;
  std::shared_ptr<const TriangleMesh> mesh;  // null: the primitive is exact
};

RealShape RandomRealShape(UnknownShape shape, Rng& rng) {
  switch (shape) {
    case UnknownShape::kBottle: {
      const double radius = rng.Uniform(0.028, 0.042);
      const std::vector<Eigen::Vector2d> profile = BottleProfile(radius, rng);
      const double height = profile.back().y() - profile.front().y();
      return {Primitive::Cylinder({}, radius, height), std::make_shared<const TriangleMesh>(MakeRevolvedMesh(profile, 96))};
    }
    case UnknownShape::kTaperedCan: {
      // A can or a tub: the top's radius 75-90% of the bottom's; the cylinder of the same volume.
      const double bottom = rng.Uniform(0.03, 0.055), top = bottom * rng.Uniform(0.75, 0.9);
      const double height = bottom * rng.Uniform(1.2, 3.0);
      const double radius = std::sqrt((bottom * bottom + bottom * top + top * top) / 3);
      return {Primitive::Cylinder({}, radius, height),
              std::make_shared<const TriangleMesh>(MakeRevolvedMesh({{bottom, -0.5 * height}, {top, 0.5 * height}}, 96))};
    }
    case UnknownShape::kRoundedBox: {
      // The box families of RandomCuboid, edges rounded by 15-35% of the thinnest side's half.
      const Primitive box = RandomCuboid(rng);
      const double radius = 0.5 * box.size.minCoeff() * rng.Uniform(0.15, 0.35);
      return {box, std::make_shared<const TriangleMesh>(MakeRoundedBoxMesh(box.size, radius, 4))};
    }
    case UnknownShape::kLeaningBox:
      return {RandomCuboid(rng), nullptr};
    case UnknownShape::kPrimitive: break;
  }
  THROW_CHECK_MSG(false, << "not a real shape");
  return {};
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(LayoutOptions, num_primitives, real_shape_fraction, cylinder_fraction, lying_cylinder_fraction, clutter, table_min_height, table_max_height, num_cabinets)

bool LayoutOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("num_primitives", num_primitives, 0, 40)
      .InRange("real_shape_fraction", real_shape_fraction, 0.0, 1.0)
      .InRange("cylinder_fraction", cylinder_fraction, 0.0, 1.0)
      .InRange("lying_cylinder_fraction", lying_cylinder_fraction, 0.0, 1.0)
      .Greater("table_min_height", table_min_height, 0.2)
      .AtLeast("table_max_height", table_max_height, table_min_height)
      .Less("table_max_height", table_max_height, 1.5)
      .InRange("num_cabinets", num_cabinets, 0, 12);
}

Eigen::Vector3d TabletopLayout::ObjectsCentre() const {
  if (objects.empty()) return Eigen::Vector3d(0, 0, table_height);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const PlacedObject& object : objects) sum += object.world_from_object.translation;
  Eigen::Vector3d centre = sum / static_cast<double>(objects.size());
  centre.z() = table_height + 0.04;
  return centre;
}

double SeparatingDistance(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto* polygon : {&a, &b}) {
    for (std::size_t i = 0; i < polygon->size(); ++i) {
      const Eigen::Vector2d edge = (*polygon)[(i + 1) % polygon->size()] - (*polygon)[i];
      if (edge.norm() < 1e-12) continue;
      const Eigen::Vector2d normal = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double b_min = a_min, b_max = -a_min;
      for (const Eigen::Vector2d& p : a) {
        a_min = std::min(a_min, p.dot(normal));
        a_max = std::max(a_max, p.dot(normal));
      }
      for (const Eigen::Vector2d& p : b) {
        b_min = std::min(b_min, p.dot(normal));
        b_max = std::max(b_max, p.dot(normal));
      }
      best = std::max(best, std::max(b_min - a_max, a_min - b_max));
    }
  }
  return best;
}

TabletopLayout GenerateLayout(const LayoutOptions& options, const std::vector<const TriangleMesh*>& known_meshes,
                              Rng& rng, const std::vector<int>& beside) {
  TabletopLayout layout;
  layout.table_size = Eigen::Vector2d(rng.Uniform(0.9, 1.4), rng.Uniform(0.7, 1.0));
  layout.table_height = rng.Uniform(options.table_min_height, options.table_max_height);
  layout.room_half_size = Eigen::Vector2d(rng.Uniform(1.6, 2.6), rng.Uniform(1.6, 2.6));
  const ClutterParameters clutter = ParametersOf(options.clutter);

  // Shapes to place, in order: known meshes, then primitives.
  struct ToPlace {
    Candidate candidate;
    std::optional<Primitive> primitive;
    int known_index;
    UnknownShape shape = UnknownShape::kPrimitive;
    std::shared_ptr<const TriangleMesh> mesh;
  };
  std::vector<ToPlace> shapes;
  for (std::size_t k = 0; k < known_meshes.size(); ++k) {
    const Eigen::AlignedBox3d box = known_meshes[k]->BoundingBox();
    Candidate candidate;
    candidate.rest = Rigid3d(StableBoxRotation(box.sizes(), rng), Eigen::Vector3d::Zero());
    candidate.bottom_in_rest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3f& v : known_meshes[k]->vertices) {
      candidate.points_in_rest.push_back(candidate.rest * v.cast<double>());
      candidate.bottom_in_rest = std::min(candidate.bottom_in_rest, candidate.points_in_rest.back().z());
    }
    shapes.push_back({std::move(candidate), std::nullopt, static_cast<int>(k), UnknownShape::kPrimitive, nullptr});
  }
  for (int i = 0; i < options.num_primitives; ++i) {
    // (No draw without real shapes: the layouts of perfect primitives stay as they were.)
    const UnknownShape shape = options.real_shape_fraction > 0 && rng.Bernoulli(options.real_shape_fraction)
                                   ? static_cast<UnknownShape>(rng.UniformInt(1, 4))
                                   : UnknownShape::kPrimitive;
    std::shared_ptr<const TriangleMesh> mesh;
    Primitive primitive;
    if (shape == UnknownShape::kPrimitive) {
      primitive = RandomPrimitive(options, rng);
    } else {
      RealShape real = RandomRealShape(shape, rng);
      primitive = real.primitive;
      mesh = std::move(real.mesh);
    }
    Candidate candidate;
    if (shape == UnknownShape::kBottle || shape == UnknownShape::kTaperedCan) {
      // Standing on its base; its footprint from its own vertices.
      for (const Eigen::Vector3f& v : mesh->vertices) candidate.points_in_rest.push_back(v.cast<double>());
      candidate.bottom_in_rest = -0.5 * primitive.height();
    } else if (primitive.type == Primitive::Type::kCylinder) {
      const bool lying = rng.Bernoulli(options.lying_cylinder_fraction);
      candidate.rest = Rigid3d(lying ? Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))
                                     : Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d::Zero());
      for (const Eigen::Vector3d& p : CylinderRim(primitive.radius(), primitive.height())) {
        candidate.points_in_rest.push_back(candidate.rest * p);
      }
      // The rim polygon is circumscribed (a safe footprint); the true lowest point is exact.
      candidate.bottom_in_rest = lying ? -primitive.radius() : -0.5 * primitive.height();
    } else {
      candidate.rest = Rigid3d(StableBoxRotation(primitive.size, rng), Eigen::Vector3d::Zero());
      if (shape == UnknownShape::kLeaningBox) {
        // Tipped onto one bottom edge, as against a neighbour.
        const double tilt = (rng.Bernoulli(0.5) ? 1 : -1) * rng.Uniform(8, 20) * M_PI / 180;
        candidate.rest = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero()) *
                         candidate.rest;
      }
      // A rounded box's bounding box: its exact bottom, a footprint a little wider at the corners.
      for (const Eigen::Vector3d& p : BoxCorners(primitive.size)) candidate.points_in_rest.push_back(candidate.rest * p);
      candidate.bottom_in_rest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& p : candidate.points_in_rest) candidate.bottom_in_rest = std::min(candidate.bottom_in_rest, p.z());
    }
    shapes.push_back({std::move(candidate), primitive, -1, shape, std::move(mesh)});
  }

  std::vector<int> placed_of_known(known_meshes.size(), -1);  // index in layout.objects
  for (const ToPlace& shape : shapes) {
    // Centre the resting shape: footprint centre at x, y = 0 and bottom at z = 0.
    Eigen::AlignedBox3d bounds;
    for (const Eigen::Vector3d& p : shape.candidate.points_in_rest) bounds.extend(p);
    const Eigen::Vector3d recentre(-bounds.center().x(), -bounds.center().y(), -shape.candidate.bottom_in_rest);
    std::vector<Eigen::Vector3d> recentred;
    for (const Eigen::Vector3d& p : shape.candidate.points_in_rest) recentred.push_back(p + recentre);
    // The footprint of a yawed shape is the yawed footprint: one hull per shape.
    const std::vector<Eigen::Vector2d> hull_in_rest = ConvexHullXy(recentred);
    bool placed = false;
    for (int attempt = 0; attempt < 400 && !placed; ++attempt) {
      const double yaw = rng.Uniform(-M_PI, M_PI);
      const Eigen::Quaterniond yaw_rotation(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      Eigen::Vector2d xy(rng.Uniform(-clutter.area_half_x, clutter.area_half_x),
                         rng.Uniform(-clutter.area_half_y, clutter.area_half_y));
      // A known mesh placed beside another goes against it (at most 1 cm apart); in touching
      // clutter every object goes against a random placed one.
      const int beside_known = shape.known_index >= 0 && shape.known_index < static_cast<int>(beside.size())
                                   ? beside[shape.known_index]
                                   : -1;
      double gap = rng.Uniform(clutter.min_gap, clutter.max_gap);
      if (beside_known >= 0) gap = std::min(gap, 0.01);
      const int anchor_index = beside_known >= 0 ? placed_of_known[beside_known]
                               : options.clutter == Clutter::kTouching && !layout.objects.empty()
                                   ? rng.UniformInt(0, static_cast<int>(layout.objects.size()) - 1)
                                   : -1;
      const Eigen::Rotation2Dd yaw_2d(yaw);
      auto footprint_at = [&](const Eigen::Vector2d& position) {
        std::vector<Eigen::Vector2d> footprint;
        for (const Eigen::Vector2d& p : hull_in_rest) footprint.push_back(yaw_2d * p + position);
        return footprint;
      };
      auto clearance = [&](const std::vector<Eigen::Vector2d>& footprint) {
        double smallest = std::numeric_limits<double>::infinity();
        for (const PlacedObject& other : layout.objects) {
          smallest = std::min(smallest, SeparatingDistance(footprint, other.footprint));
        }
        return smallest;
      };
      if (anchor_index >= 0) {
        // Slide towards the anchor until the gap is closed: bisection on the distance from its
        // centre along a random direction.
        const PlacedObject& anchor = layout.objects[anchor_index];
        const Eigen::Vector2d from = anchor.world_from_object.translation.head<2>();
        const double angle = rng.Uniform(-M_PI, M_PI);
        const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
        double lo = 0, hi = 0.6;
        if (clearance(footprint_at(from + hi * direction)) < gap) continue;
        for (int step = 0; step < 30; ++step) {
          const double mid = 0.5 * (lo + hi);
          (clearance(footprint_at(from + mid * direction)) < gap ? lo : hi) = mid;
        }
        xy = from + hi * direction;
      }
      std::vector<Eigen::Vector2d> footprint = footprint_at(xy);
      bool inside = true;
      for (const Eigen::Vector2d& p : footprint) {
        inside &= std::abs(p.x()) < clutter.area_half_x + 0.1 && std::abs(p.y()) < clutter.area_half_y + 0.1 &&
                  std::abs(p.x()) < 0.5 * layout.table_size.x() - 0.03 &&
                  std::abs(p.y()) < 0.5 * layout.table_size.y() - 0.03;
      }
      if (!inside || clearance(footprint) < gap) continue;
      PlacedObject object;
      const Rigid3d world_from_rest(yaw_rotation, Eigen::Vector3d(xy.x(), xy.y(), layout.table_height) +
                                                      yaw_rotation * recentre);
      object.world_from_object = world_from_rest * shape.candidate.rest;
      if (shape.primitive) {
        object.primitive = *shape.primitive;
        object.primitive->world_from_shape = object.world_from_object;
      }
      object.known_index = shape.known_index;
      object.shape = shape.shape;
      object.mesh = shape.mesh;
      object.footprint = std::move(footprint);
      if (shape.known_index >= 0) placed_of_known[shape.known_index] = static_cast<int>(layout.objects.size());
      layout.objects.push_back(std::move(object));
      placed = true;
    }
    if (!placed) spdlog::warn("synth: no free spot for an object after 400 tries; left it out");
  }
  // Cabinets last, so that a layout without them draws what it drew before they existed.
  const int first_wall = options.num_cabinets > 0 ? rng.UniformInt(0, 3) : 0;
  for (int k = 0; k < options.num_cabinets; ++k) {
    const int wall = (first_wall + k) % 4;
    const bool along_x = wall < 2;  // walls 0 and 1 at y = +-, 2 and 3 at x = +-
    const double sign = wall % 2 == 0 ? 1 : -1;
    const double length = 2 * (along_x ? layout.room_half_size.x() : layout.room_half_size.y());
    const double width = rng.Uniform(0.5, 1.0), height = rng.Uniform(0.8, 2.0);
    // No deeper than leaves 15 cm beside the room walk (synth/camera_path.h).
    const double wall_distance = along_x ? layout.room_half_size.y() : layout.room_half_size.x();
    const double table_half = 0.5 * (along_x ? layout.table_size.y() : layout.table_size.x());
    const double depth = std::min(rng.Uniform(0.35, 0.5), wall_distance - 0.03 - table_half - kRoomPathClearance - 0.15);
    if (depth < 0.2) continue;
    for (int attempt = 0; attempt < 50; ++attempt) {
      const double along = rng.Uniform(-0.5 * (length - width), 0.5 * (length - width));
      const double across = sign * (wall_distance - 0.5 * depth - 0.03);
      Cabinet cabinet;
      cabinet.centre = along_x ? Eigen::Vector3d(along, across, 0.5 * height) : Eigen::Vector3d(across, along, 0.5 * height);
      cabinet.size = along_x ? Eigen::Vector3d(width, depth, height) : Eigen::Vector3d(depth, width, height);
      const auto apart = [&](const Cabinet& other) {
        return ((cabinet.centre - other.centre).head<2>().cwiseAbs() - 0.5 * (cabinet.size + other.size).head<2>())
                   .maxCoeff() > 0.02;
      };
      if (std::all_of(layout.cabinets.begin(), layout.cabinets.end(), apart)) {
        layout.cabinets.push_back(cabinet);
        break;
      }
    }
  }
  return layout;
}

}  // namespace mvf
