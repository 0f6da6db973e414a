// Triangle meshes with optional per-vertex normals, per-corner texture coordinates and
// materials, as read from OBJ/PLY and made by the generator.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "mvf/geometry/rigid3d.h"
#include "mvf/util/random.h"

namespace mvf {

struct Material {
  std::string name;
  Eigen::Vector3f diffuse = Eigen::Vector3f::Constant(0.8f);  // RGB in [0, 1], used without texture
  cv::Mat texture;  // CV_8UC3, BGR as OpenCV loads it; empty for none
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  // Optional, one per vertex: smooth shading normals.
  std::vector<Eigen::Vector3f> vertex_normals;
  // Optional, three per triangle (corner order): texture coordinates, OBJ convention (v up).
  std::vector<Eigen::Vector2f> triangle_uvs;
  // Optional, one per triangle: index into `materials`. Without it, triangles use materials[0].
  std::vector<int> triangle_materials;
  std::vector<Material> materials;

  bool HasUvs() const { return triangle_uvs.size() == 3 * triangles.size(); }
  Eigen::AlignedBox3d BoundingBox() const;
  // Applies x -> T x to vertices and rotates normals.
  void Transform(const Rigid3d& transform);
  void Scale(double factor);
  // Material index of triangle t (0 when none are listed).
  int MaterialOf(std::size_t t) const {
    return triangle_materials.empty() ? 0 : triangle_materials[t];
  }
  // BGR albedo in [0, 1] at barycentric coordinates (u, v) of corners 1 and 2 of triangle t: its
  // material's texture (bilinear, wrapping) where it has one and uvs, else its diffuse colour.
  Eigen::Vector3f AlbedoAt(std::size_t t, float u, float v) const;
};

// Points drawn uniformly over the surface area, about one per spacing^2 (at least one per mesh).
struct SurfaceSamples {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> colors;  // RGB albedo in [0, 1] (TriangleMesh::AlbedoAt)
};
SurfaceSamples SampleSurface(const TriangleMesh& mesh, double spacing, Rng& rng);

// Appends `part`'s vertices and triangles (re-indexed) to `mesh`; normals, uvs and materials are
// not carried over.
void AppendGeometry(const TriangleMesh& part, TriangleMesh* mesh);

// Axis-aligned box centred at the origin with edge lengths `size`. Each face has its own four
// vertices and flat normals; uvs put the six faces in a 3x2 atlas (+x, -x, +y / -y, +z, -z).
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size);

// A box like MakeBoxMesh whose 12 edges and 8 corners are rounded with `radius` (the inner box of
// size - 2 radius, grown by a ball of that radius), each rounded band in `steps` rows of vertices
// per face; smooth normals, the same atlas uvs as MakeBoxMesh. Requires 0 < 2 radius < every side.
TriangleMesh MakeRoundedBoxMesh(const Eigen::Vector3d& size, double radius, int steps);

// Closed cylinder centred at the origin, axis z. The side is smooth-shaded and maps the top
// three quarters of the texture (u around the axis); the caps map two discs in the bottom quarter.
TriangleMesh MakeCylinderMesh(double radius, double height, int segments);

// The solid of revolution about z of `profile`: (radius, z) pairs from the bottom to the top, z
// increasing, radii > 0, closed by flat caps at both ends. Smooth-shaded side (u around the
// axis, v along the profile over the whole texture); the caps map to the texture's corner.
TriangleMesh MakeRevolvedMesh(const std::vector<Eigen::Vector2d>& profile, int segments);

}  // namespace mvf
