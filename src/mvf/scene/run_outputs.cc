// After the levels: the integration (known objects win over primitives) and every output `run`
// writes besides the levels' own files (docs/formats.md).
#include <algorithm>

#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "mvf/export/gltf_export.h"
#include "mvf/export/planner_exports.h"
#include "mvf/grasp/grasps_json.h"
#include "mvf/integration/integration.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/stage_names.h"
#include "mvf/report/html.h"
#include "mvf/report/pages.h"
#include "mvf/scene/level_stage.h"
#include "mvf/scene/pipeline.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

// primitives.ply: the model's solids as one coloured mesh (removed when there are none).
void WriteSolidsPly(const SceneModel& model, const std::filesystem::path& out) {
  TriangleMesh solids;
  std::vector<Eigen::Vector3f> colours;
  for (const ScenePrimitive& primitive : model.primitives) {
    const TriangleMesh mesh = primitive.shape.ToMesh();
    AppendGeometry(mesh, &solids);
    colours.insert(colours.end(), mesh.vertices.size(), PrimitiveColour(primitive.shape.type));
  }
  std::filesystem::remove(out / "primitives.ply");
  if (!solids.triangles.empty()) WriteMeshPly(out / "primitives.ply", solids, colours);
}

}  // namespace

void IntegrateLevels(const RunInputs& inputs, RunState* state) {
  PipelineResult& result = state->result;
  const std::vector<bool> inside = InsideLargerSolids(result.model, inputs.known_models, inputs.options.integration);
  if (std::find(inside.begin(), inside.end(), true) != inside.end()) {
    std::vector<SceneObject> kept;
    std::string names;
    for (std::size_t o = 0; o < inside.size(); ++o) {
      const SceneObject& object = result.model.objects[o];
      if (!inside[o]) {
        kept.push_back(object);
        continue;
      }
      const Eigen::Vector3d& at = object.world_from_object.translation;
      names += fmt::format("{}{} at ({:.3f}, {:.3f}, {:.3f})", names.empty() ? "" : ", ", object.name, at.x(), at.y(),
                           at.z());
    }
    result.objects_inside_solids = static_cast<int>(inside.size() - kept.size());
    result.model.objects = std::move(kept);
    spdlog::warn("run: found by their shape alone inside a larger Level 2 solid, part of an unknown object, "
                 "not reported (integration.min_shape_share): {}",
                 names);
  }
  const std::vector<bool> explained = ExplainedByKnownObjects(result.model, inputs.known_models, inputs.options.integration);
  if (std::find(explained.begin(), explained.end(), true) == explained.end()) return;
  std::vector<ScenePrimitive> kept;
  for (std::size_t p = 0; p < explained.size(); ++p) {
    (explained[p] ? result.model.explained_primitives : kept).push_back(result.model.primitives[p]);
  }
  result.num_primitives_explained = static_cast<int>(result.model.primitives.size() - kept.size());
  result.model.primitives = std::move(kept);
  spdlog::info("run: {} primitives are known objects and were dropped", result.num_primitives_explained);
}

void LabelIntegratedCloud(const RunInputs& inputs, RunState* state) {
  PipelineResult& result = state->result;
  const SceneModel& model = result.model;
  const bool later_levels = std::any_of(model.levels.begin(), model.levels.end(), [](int l) { return l > 1; });
  if (state->Cloud().points.empty() || !later_levels) return;
  result.labels = LabelCloud(state->Cloud(), model, inputs.known_models, inputs.options.labels);
}

void WriteRunOutputs(const RunInputs& inputs, RunState* state) {
  const std::filesystem::path& out = inputs.out;
  const PipelineOptions& options = inputs.options;
  PipelineResult& result = state->result;
  SceneModel& model = result.model;
  if (options.Requests(2)) WriteSolidsPly(model, out);
  std::sort(model.levels.begin(), model.levels.end());

  Timer timer;
  std::vector<CaptureFrame> refined_frames = inputs.capture.frames;
  for (std::size_t i = 0; i < refined_frames.size(); ++i) {
    refined_frames[i].world_from_camera = model.frames[i].world_from_camera;
  }
  WriteColmapText(ColmapModelFromFrames(refined_frames), out / "colmap");
  // What planners and simulators load: the solids and known objects as a MoveIt scene and a URDF,
  // the occupied space as an OctoMap (the dense cloud where Level 1 is in the model).
  const std::string scene_name = CaptureName(inputs.capture.folder);
  const PointCloud& cloud = state->Cloud();
  WriteMoveItScene(out / "planning_scene.scene", scene_name, model, inputs.known_models);
  WriteSceneUrdf(out / "scene.urdf", scene_name, model, inputs.capture);
  WriteSceneGlb(out / "scene.glb", scene_name, model, cloud, inputs.known_models);
  WriteOctoMap(out / "occupancy.bt", cloud, model, inputs.known_models, options.octomap);
  WriteJsonAtomically(out / "options.json", PipelineOptionsToJson(options));
  std::filesystem::remove(out / "labelled_cloud.ply");
  model.labelled_cloud.clear();
  if (result.labels) {
    WriteLabelledCloudPly(out / "labelled_cloud.ply", cloud, *result.labels);
    model.labelled_cloud = "labelled_cloud.ply";
  }
  std::filesystem::remove(out / "grasps.json");
  std::filesystem::remove(out / "moveit_grasps.json");
  model.grasps.clear();
  if (result.grasps) {
    WriteGraspPlan(*result.grasps, out / "grasps.json");
    WriteMoveItGrasps(*result.grasps, out / "moveit_grasps.json");
    model.grasps = "grasps.json";
  }
  WritePages(out, scene_name, model, cloud, inputs.known_models, result.labels ? &*result.labels : nullptr,
             options.pages);
  state->RecordTiming(stage_names::kWrite, timer.ElapsedSeconds());
  WriteSceneModel(model, out / "scene_model.json");
}

}  // namespace mvf
