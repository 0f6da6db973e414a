// Files that motion planners load, made from a finished scene model (world frame, metres):
// a MoveIt planning-scene text file and an OctoMap of the occupied space.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mvf/geometry/point_cloud.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

// The MoveIt planning-scene text format (read by moveit_core's
// PlanningScene::loadGeometryFromStream; docs/references.md): line 1 the scene name, then per object
// `* NAME`, its number of shapes and per shape its type, dimensions, position, orientation
// quaternion (x y z w) and colour (r g b a); `.` ends the file. Primitives become `box` (x y z) and
// `cylinder` (radius length, axis z) objects named primitive_NNN; known objects become `mesh`
// objects (their model's vertices and triangles in the object frame, at the fused pose) named
// after the object (NAME_2, NAME_3, ... for further instances). `models` gives the known objects'
// meshes by name; an object without one is skipped (logged). Written atomically.
void WriteMoveItScene(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                      const std::vector<ObjectModel>& models);

// The table as the exports draw it: a slab `size` wide and `thickness` thick whose top face lies
// on the model's table plane, centred under the cameras' mean position; its frame at the slab's
// centre, z along the plane's normal. nullopt without a table plane or frames.
std::optional<Rigid3d> TableSlabPose(const SceneModel& model, double thickness);

// A URDF of the static scene, for simulators (Isaac Sim, Gazebo, PyBullet) and planners: a `world`
// link; the table (a 2 cm slab under the plane, 1 m square about the cameras' centre, when the
// model has one) as link `table`; each primitive as link primitive_NNN with a box or cylinder
// (axis z) visual and collision; each known object as a link named after it (NAME_2, ... for
// further instances) whose visual and collision are its capture mesh (`file://` absolute path,
// `scale` its mesh_scale); each joined to `world` by a fixed joint at its pose (xyz, rpy: roll about
// x, then pitch about y, then yaw about z, fixed axes). No inertias: every link is static.
// Written atomically.
void WriteSceneUrdf(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                    const Capture& capture);

struct OctoMapOptions {
  double resolution_m = 0.01;  // leaf size, (0.001, 1]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(OctoMapOptions);

// An OctoMap (liboctomap OcTree, `.bt` as OcTree::writeBinary writes it; MoveIt and RViz load it)
// whose occupied leaves are the cloud's points, the primitives' volumes and the known objects'
// surfaces at their poses; every other leaf is unknown (the cloud has no free-space rays).
// Returns the number of occupied leaves. Written atomically.
std::size_t WriteOctoMap(const std::filesystem::path& path, const PointCloud& cloud, const SceneModel& model,
                         const std::vector<ObjectModel>& models, const OctoMapOptions& options);

}  // namespace mvf
