// Random tabletop layouts: a table, its room, and objects resting on the table without
// interpenetration.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

enum class Clutter { kSparse, kDefault, kTouching };
MVF_DEFINE_ENUM_NAMES(Clutter, {Clutter::kSparse, "sparse"}, {Clutter::kDefault, "default"},
                      {Clutter::kTouching, "touching"});

// What an unknown object is made as: a perfect primitive, or a real shape whose ground truth is
// the primitive that fits it best (docs/formats.md): a bottle (a body, a rounded shoulder and a
// neck; truth: the cylinder of its body's radius and its whole height), a box with rounded edges
// and corners (truth: its bounding cuboid), a can that tapers towards its top (truth: the cylinder
// of its volume and height) or a box tilted 8-20 deg on one edge, as one leaning on another
// (truth: itself).
enum class UnknownShape { kPrimitive, kBottle, kRoundedBox, kTaperedCan, kLeaningBox };
MVF_DEFINE_ENUM_NAMES(UnknownShape, {UnknownShape::kPrimitive, "primitive"}, {UnknownShape::kBottle, "bottle"},
                      {UnknownShape::kRoundedBox, "rounded_box"}, {UnknownShape::kTaperedCan, "tapered_can"},
                      {UnknownShape::kLeaningBox, "leaning_box"});

struct LayoutOptions {
  int num_primitives = 8;  // unknown objects (cuboids and cylinders), [0, 40]
  // Share of the unknown objects made as real shapes (UnknownShape, each kind equally likely)
  // instead of perfect primitives, [0, 1].
  double real_shape_fraction = 0;
  double cylinder_fraction = 0.5;  // share of unknown objects that are cylinders, [0, 1]
  double lying_cylinder_fraction = 0.3;  // share of cylinders lying on their side, [0, 1]
  // Sparse: gaps of 6-12 cm; default: 1.5-5 cm; touching: objects placed against each other
  // (0.5-2 mm gaps).
  Clutter clutter = Clutter::kDefault;
  double table_min_height = 0.70, table_max_height = 0.80;  // metres, top above the floor
  // Cabinets along the room's walls (0.5-1 m wide, 0.35-0.5 m deep but shallower where a room walk
  // needs the space, 0.8-2 m tall), as in a kitchen: what a room-size scan sees beside the table,
  // [0, 12]. One that finds no place is left out.
  int num_cabinets = 0;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(LayoutOptions);

// An object placed on the table: the unknown ones carry their primitive, the known ones the index
// of their mesh in the list given to GenerateLayout.
struct PlacedObject {
  Rigid3d world_from_object;
  std::optional<Primitive> primitive;  // unknown objects (world_from_shape == world_from_object)
  UnknownShape shape = UnknownShape::kPrimitive;
  // A real shape's surface in the object frame (where `primitive` is its best fit); null for a
  // perfect primitive (its own mesh) and a known object.
  std::shared_ptr<const TriangleMesh> mesh;
  int known_index = -1;                // known objects
  std::vector<Eigen::Vector2d> footprint;  // convex polygon on the table, world xy, CCW
};

// A box standing on the floor against a wall (room furniture, not an object of the scene).
struct Cabinet {
  Eigen::Vector3d centre, size;  // world frame, axis-aligned
};

struct TabletopLayout {
  Eigen::Vector2d table_size;  // x, y extents of the top, metres
  double table_height = 0;     // z of the top surface; the world's z axis points up, floor z = 0
  Eigen::Vector2d room_half_size;  // walls at x = +-, y = +-, around the table centre (0, 0)
  std::vector<PlacedObject> objects;
  std::vector<Cabinet> cabinets;
  // Centre of the objects on the table (look-at target of the cameras).
  Eigen::Vector3d ObjectsCentre() const;
};

// Places `known_meshes` (metres, mesh frame) first, then the unknown primitives. Each rests on a
// stable face (a face of its bounding box for meshes) with random yaw; footprints are kept apart
// by the clutter gap. Objects that find no free spot after many tries are left out (logged).
// beside[k] >= 0 (an earlier known mesh) places known mesh k against that one, at most 1 cm
// apart: two instances of one object side by side.
TabletopLayout GenerateLayout(const LayoutOptions& options, const std::vector<const TriangleMesh*>& known_meshes,
                              Rng& rng, const std::vector<int>& beside = {});

// Smallest separation of two convex polygons along their edge normals (negative when they
// overlap); a lower bound of their distance.
double SeparatingDistance(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

}  // namespace mvf
