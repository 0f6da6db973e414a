// OUT/index.html: a self-contained page that shows a scene model in 3D (three.js, bundled into the
// page, so it opens offline from disk): the dense cloud, the surface mesh, the camera path, the primitives (coloured
// by type), the known objects' models at their poses and, when given, the true solids as
// wireframes, each layer with a toggle.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/grasp/grasp_planner.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

// One mesh of the page, in the world frame.
struct ViewerMesh {
  std::string name;
  std::string layer;  // "primitives", "objects", "grasps" or "truth" (one toggle each)
  TriangleMesh mesh;  // vertices and triangles are used
  Eigen::Vector3f colour = Eigen::Vector3f::Constant(0.7f);  // RGB in [0, 1]
  float opacity = 1.0f;
  bool wireframe = false;  // drawn as its feature edges
};

struct ViewerContent {
  std::string title;
  PointCloud cloud;  // may be empty; colours in [0, 1] when present
  TriangleMesh surface;  // Level 1's surface mesh (vertices, triangles); may be empty
  std::vector<Eigen::Vector3f> surface_colors;  // per surface vertex, RGB in [0, 1], or empty
  std::vector<PointLabel> labels;  // per cloud point, or empty: the page can colour points by label
  std::vector<Rigid3d> world_from_camera;  // the camera path
  std::vector<ViewerMesh> meshes;
};

struct ViewerOptions {
  std::size_t max_points = 400000;  // cloud points on the page (an even subsample beyond), > 0
  // Surface mesh triangles on the page: a larger mesh is simplified by vertex clustering, > 0.
  std::size_t max_surface_triangles = 150000;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ViewerOptions);

// The model's layers: `cloud` (its dense cloud, with `labels` when given), the cameras, the
// primitives (cuboids orange, cylinders blue) and the known objects (`models` by name; an object
// without one is skipped).
ViewerContent SceneViewerContent(const std::string& title, const SceneModel& model, PointCloud cloud,
                                 const std::vector<ObjectModel>& models, const CloudLabels* labels = nullptr);

// Adds the surface mesh of `file` (a coloured PLY, `surface_mesh` of the scene model).
void AddSurfaceMesh(const std::filesystem::path& file, ViewerContent* content);

// Adds the true solids as wireframes (layer "truth").
void AddTruthSolids(const std::vector<Primitive>& solids, ViewerContent* content);

// Adds each object's best grasp as a wireframe of the gripper's boxes at the grasp, its fingers
// at the approach's opening (layer "grasps").
void AddGrasps(const GraspPlan& plan, ViewerContent* content);

// Writes the page atomically.
void WriteViewerPage(const std::filesystem::path& path, const ViewerContent& content,
                     const ViewerOptions& options = {});

}  // namespace mvf
