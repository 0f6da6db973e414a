// A static scene of triangle meshes for ray casting with Embree 3.
//
// Embree is called directly: Open3D 0.16's RaycastingScene as packaged in Debian 12 returns no
// hits at all, and a z-buffer rasteriser of our own would need its own clipping, shadow maps and
// distortion handling, all of which ray casting gives for free (distorted cameras just cast
// their rays through the undistorted pixel directions).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"

namespace mvf {

// What masks show for the pixels of one mesh.
struct RenderLabels {
  std::uint16_t instance_id = 0;  // 0 = no instance
  std::uint8_t class_id = 0;
  bool casts_shadows = true;  // false: invisible to shadow rays (e.g. room walls)
};

class RenderScene {
 public:
  RenderScene();
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  // Adds a mesh whose vertices are in the world frame. Must be called before Commit().
  void AddMesh(TriangleMesh mesh_in_world, RenderLabels labels);
  // Builds the acceleration structure; the scene is read-only and thread-safe afterwards.
  void Commit();

  struct Hit {
    float distance;  // along the ray, in units of its direction vector
    unsigned mesh;   // index in the order of AddMesh
    unsigned triangle;
    float u, v;  // barycentric coordinates of corners 1 and 2
    Eigen::Vector3f geometric_normal;  // unnormalised, world frame
  };
  // The first hit in (near, far), or nullopt.
  std::optional<Hit> Intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                               float near, float far) const;
  // True when a shadow caster lies in (near, far) along the ray.
  bool Occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near,
                float far) const;

  const TriangleMesh& mesh(unsigned index) const { return meshes_[index]; }
  const RenderLabels& labels(unsigned index) const { return labels_[index]; }
  std::size_t num_meshes() const { return meshes_.size(); }

 private:
  struct Handles;
  std::unique_ptr<Handles> handles_;
  std::vector<TriangleMesh> meshes_;
  std::vector<RenderLabels> labels_;
  bool committed_ = false;
};

}  // namespace mvf
