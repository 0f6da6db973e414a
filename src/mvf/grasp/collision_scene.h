// The scene as the grasp planner's collision checks see it: bodies of FCL (the collision library
// of MoveIt; docs/references.md), each with an id, tested against oriented boxes (the gripper's
// fingers and palm, gripper.h).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace mvf {

class CollisionScene {
 public:
  CollisionScene();
  ~CollisionScene();
  CollisionScene(CollisionScene&&) noexcept;
  CollisionScene& operator=(CollisionScene&&) noexcept;

  // Each Add returns the body's id (0, 1, ... in the order of the calls).
  int AddPrimitive(const Primitive& solid);
  // A triangle mesh (vertices in its own frame) at `world_from_mesh`, tested by its surface: an
  // oriented box wholly inside a closed mesh does not touch it.
  int AddMesh(const TriangleMesh& mesh, const Rigid3d& world_from_mesh);
  // The solid half-space under the plane (n, d), n.x + d = 0, unit n pointing up: the table and
  // everything below it.
  int AddHalfspaceBelow(const Eigen::Vector4d& plane);
  // Occupied cubes of edge `resolution` metres (an OctoMap octree), at the cells holding at least
  // `min_points` of `points` (fewer are taken for noise). Returns -1 and adds nothing when no cell
  // qualifies.
  int AddOccupiedCells(const std::vector<Eigen::Vector3d>& points, double resolution, int min_points);

  std::size_t size() const;

  // The lowest id of a body that the box (edge lengths `size`, centred at `world_from_box`)
  // touches, `ignore` left out; -1 for none. Thread-safe.
  int FirstHit(const Rigid3d& world_from_box, const Eigen::Vector3d& size, int ignore = -1) const;
  // Whether the box touches body `body` moved to `world_from_body` (its own frame's pose, for a
  // body added at the identity: the planner's perturbed object poses). Thread-safe.
  bool Touches(int body, const Rigid3d& world_from_body, const Rigid3d& world_from_box, const Eigen::Vector3d& size) const;

 private:
  int AddObject(std::shared_ptr<fcl::CollisionGeometry<double>> geometry, const Rigid3d& pose);
  struct Bodies;
  std::unique_ptr<Bodies> bodies_;
};

}  // namespace mvf
