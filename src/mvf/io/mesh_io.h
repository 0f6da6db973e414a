// Mesh and point cloud files. Readers dispatch on the extension through one table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/point_cloud.h"

namespace mvf {

// Reads a triangle mesh: .obj (with .mtl and textures, via tinyobjloader) or .ply (via Open3D).
// Missing vertex normals are computed (area-weighted). Throws std::runtime_error naming the file
// when it is missing, unreadable, of an unknown extension, or has no triangles or non-finite
// coordinates.
TriangleMesh ReadMesh(const std::filesystem::path& path);

// Writes an OBJ with one material whose texture (materials[0].texture, if any) is written as
// `<stem>.png` beside it, plus `<stem>.mtl`. Each file is written atomically.
void WriteObj(const std::filesystem::path& path, const TriangleMesh& mesh);

// Binary little-endian PLY of a triangle mesh with one RGB colour ([0, 1]) per vertex (or none
// when `vertex_colors` is empty) and vertex normals (the mesh's own, or Open3D's area-weighted
// ones when it has none); written atomically. Requires at least one triangle.
void WriteMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                  const std::vector<Eigen::Vector3f>& vertex_colors);

// A PLY triangle mesh with its per-vertex RGB colours ([0, 1]; empty when the file has none), as
// WriteMeshPly writes it. Throws naming the file on failure.
TriangleMesh ReadMeshPly(const std::filesystem::path& path, std::vector<Eigen::Vector3f>* vertex_colors);

// Binary little-endian PLY with colours and normals when present; written atomically. Requires a
// non-empty cloud (Open3D writes none for zero points).
void WritePointCloudPly(const std::filesystem::path& path, const PointCloud& cloud);
// Binary or ASCII PLY point cloud (the vertices of any PLY). Throws naming the file on failure.
PointCloud ReadPointCloudPly(const std::filesystem::path& path);

}  // namespace mvf
