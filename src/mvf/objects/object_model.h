// A known object as Level 3 sees it: its mesh in metres, its DOPE cuboid and keypoints, and its
// symmetry.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mvf/eval/pose_metrics.h"
#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/mesh.h"
#include "mvf/geometry/primitive.h"
#include "mvf/io/capture.h"
#include "mvf/util/random.h"

namespace mvf {

struct ObjectModel {
  std::string name;
  TriangleMesh mesh;           // metres, in the object (mesh) frame
  Eigen::AlignedBox3d cuboid;  // DOPE cuboid, object frame
  Symmetry symmetry = Symmetry::kNone;
  std::array<Eigen::Vector3d, kNumCuboidKeypoints> keypoints;  // CuboidKeypoints(cuboid)

  // Rotations S (object frame) with pose * S equivalent to pose: the identity, and for a
  // cylindrical object `steps` turns about z (a discretisation of the continuous symmetry).
  std::vector<Eigen::Quaterniond> SymmetryRotations(int steps) const;

  // The DOPE cuboid as a solid in the world for the object at `world_from_object`.
  Primitive CuboidSolid(const Rigid3d& world_from_object) const;
};

// `cuboid` defaults to the mesh's bounding box (docs/formats.md).
ObjectModel MakeObjectModel(std::string name, TriangleMesh mesh_in_metres, Symmetry symmetry,
                            const std::optional<Eigen::AlignedBox3d>& cuboid = std::nullopt);

// The model named `name` in `models`, or nullptr.
const ObjectModel* FindObjectModel(const std::vector<ObjectModel>& models, const std::string& name);

// Every known object of `capture`, meshes loaded (in parallel) and scaled. Throws
// std::runtime_error naming the mesh file that does not load (the first in capture order).
std::vector<ObjectModel> LoadObjectModels(const Capture& capture);

// What ADD is computed on: each model's surface sampled about every `spacing` metres (drawn from
// `rng`, model after model), scored by ADD-S when the model is cylindrical.
std::vector<PoseEvalModel> MakePoseEvalModels(const std::vector<ObjectModel>& models, double spacing, Rng& rng);

}  // namespace mvf
