// The scene as one glTF 2.0 binary (OUT/scene.glb) for Blender, Isaac Sim, three.js and other
// glTF tools: metres, the robot's z-up world turned into glTF's y-up by the root node
// (-90 deg about x), and below it a node per item with its name: `table` (a 1 m x 1 m x 2 cm
// slab under the plane), `primitive_NNN` (box and cylinder meshes), each known object (its
// textured mesh; NAME_2, ... for further instances) at its pose, `point_cloud` (points with
// colours, an even subsample of at most `max_cloud_points`). Written with tinygltf (Debian);
// the test validates the file with the Khronos glTF validator.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/point_cloud.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"

namespace mvf {

struct GltfExportOptions {
  std::size_t max_cloud_points = 300000;  // 0: no cloud
};

struct GltfExportSummary {
  std::size_t nodes = 0, meshes = 0, triangles = 0, points = 0, textures = 0;
};

// Written atomically. Throws std::runtime_error naming the file when it cannot be written.
GltfExportSummary WriteSceneGlb(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                                const PointCloud& cloud, const std::vector<ObjectModel>& models,
                                const GltfExportOptions& options = {});

}  // namespace mvf
