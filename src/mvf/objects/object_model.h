// A known object as Level 3 sees it: its mesh in metres, its DOPE cuboid and keypoints, and its
// symmetry.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/mesh.h"
#include "mvf/io/capture.h"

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
};

// `cuboid` defaults to the mesh's bounding box (docs/formats.md).
ObjectModel MakeObjectModel(std::string name, TriangleMesh mesh_in_metres, Symmetry symmetry,
                            const std::optional<Eigen::AlignedBox3d>& cuboid = std::nullopt);

// Every known object of `capture`, meshes loaded and scaled. Throws std::runtime_error naming the
// mesh file that does not load.
std::vector<ObjectModel> LoadObjectModels(const Capture& capture);

}  // namespace mvf
