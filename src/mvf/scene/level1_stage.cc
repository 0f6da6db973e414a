// Level 1 as a stage of `run`: refined poses (the chosen pose refiner), the dense cloud and the
// fused depth maps and the surface mesh; writes sparse_points.ply, point_cloud.ply, mesh.ply and
// depth/NNNNNN.png.
#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/io/file_stamp.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/stage_names.h"
#include "mvf/scene/level_stage.h"
#include "mvf/scene/pipeline.h"
#include "mvf/util/registry_json.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

bool HasLevel1(const SceneModel& model) {
  return model.HasLevel(1) && !model.point_cloud.empty();
}

// Level 1's files that `model` names (its cloud and fused depth maps), read from `out`.
void ReadLevel1Files(const std::filesystem::path& out, const SceneModel& model, PointCloud* cloud,
                     std::vector<FusedDepthMap>* depth_maps) {
  *cloud = ReadPointCloudPly(out / model.point_cloud);
  depth_maps->clear();
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    if (model.frames[i].depth_map.empty()) continue;
    depth_maps->push_back({static_cast<int>(i), MillimetresToDepth(ReadDepthImage(out / model.frames[i].depth_map))});
  }
}

// The stage of pose refiner `name`: "pose_refinement" for ours, "pose_refinement_NAME" for another.
std::string PoseRefinementStage(const std::string& name) {
  return name == "mvfusion" ? std::string(stage_names::kPoseRefinement)
                            : std::string(stage_names::kPoseRefinement) + "_" + name;
}

class PosesAndCloudStage final : public LevelStage {
 public:
  int Level() const override { return 1; }

  std::vector<std::string> Stages() const override {
    std::vector<std::string> stages;
    for (const std::string& name : PoseRefiners().Names()) stages.push_back(PoseRefinementStage(name));
    for (const char* stage : {stage_names::kStereo, stage_names::kFusion, stage_names::kSurfaceMesh, stage_names::kWriteDense}) {
      stages.push_back(stage);
    }
    return stages;
  }

  std::string Key(const RunInputs& inputs) const override {
    const PipelineOptions& options = inputs.options;
    return HashKey(OptionsWithStamps(options.pose_refiner, options.scan_keyframes, options.dense));
  }

  void Run(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    const Capture& capture = inputs.capture;
    Timer timer;
    const PoseRefinerRegistry::Choice& choice = inputs.options.pose_refiner;
    const std::unique_ptr<PoseRefiner> refiner = choice.Make();
    result.poses = RefineScanKeyframes(
        *refiner, {capture, inputs.images, &inputs.sift, inputs.out / (choice.backend() + "_backend"), inputs.progress, {}},
        inputs.options.scan_keyframes);
    const RefinedPoses& refined = *result.poses;
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      result.model.frames[i].world_from_camera = refined.world_from_camera[i];
      if (refined.depth_ranges[i].second > 0) result.model.frames[i].depth_range = refined.depth_ranges[i];
    }
    result.model.kinematic_camera_from_camera = refined.kinematic_camera_from_camera;
    result.model.pose_accuracy = refined.pose_accuracy;
    std::string left_out, suspect;
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      const FrameRegistration& registration = refined.frames[i];
      result.model.frames[i].registration = registration;
      if (!registration.registered) {
        left_out += (left_out.empty() ? "" : "; ") + capture.frames[i].image + " (" + registration.note + ")";
      }
      if (!registration.suspect.empty()) suspect += (suspect.empty() ? "" : ", ") + capture.frames[i].image;
    }
    if (!left_out.empty()) {
      spdlog::warn("run: frames left out of the refinement, kept at their kinematic poses and used by no later stage: {}",
                   left_out);
    }
    if (!suspect.empty()) {
      spdlog::warn("run: frames whose refined poses are suspect (corrected beyond the arm's accuracy; scene model "
                   "frames[i].suspect): {}",
                   suspect);
    }
    if (refined.pose_accuracy && refined.pose_accuracy->placement && !refined.pose_accuracy->placement->warning.empty()) {
      spdlog::warn("run: {} (scene model pose_accuracy.placement)", refined.pose_accuracy->placement->warning);
    }
    state->RecordStage(PoseRefinementStage(choice.backend()), timer.ElapsedSeconds());
    result.dense = ReconstructDense(inputs.images, capture.Cameras(), ModelPoses(result.model), refined.visibility,
                                    refined.depth_ranges, inputs.options.dense, inputs.progress, refined.camera_masks,
                                    capture.gravity);
    if (result.dense->cloud.points.empty()) {
      throw std::runtime_error("dense reconstruction: no pixel of any depth map was confirmed by other views");
    }
    state->RecordStage(stage_names::kStereo, result.dense->stereo_s);
    state->RecordStage(stage_names::kFusion, result.dense->fusion_s);
    if (inputs.options.dense.mesh.enabled) state->RecordStage(stage_names::kSurfaceMesh, result.dense->mesh_s);
    state->depth_maps = result.dense->depth_maps;  // the maps share their pixels
  }

  void Write(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    const std::filesystem::path& out = inputs.out;
    Timer timer;
    if (!result.poses->sparse_points.points.empty()) {
      WritePointCloudPly(out / "sparse_points.ply", result.poses->sparse_points);
      result.model.sparse_points = "sparse_points.ply";
    }
    std::filesystem::remove(out / "camera_mask.png");  // an earlier run's, when this one masks nothing
    result.model.camera_mask.clear();
    if (const CameraMasks& masks = result.poses->camera_masks; masks.MaskedShare() > 0) {
      WriteImage(out / "camera_mask.png", masks.capture);
      result.model.camera_mask = "camera_mask.png";
    }
    const DenseResult& dense = *result.dense;
    WritePointCloudPly(out / "point_cloud.ply", dense.cloud);
    result.model.point_cloud = "point_cloud.ply";
    std::filesystem::remove(out / "mesh.ply");  // an earlier run's, when this one makes none
    result.model.surface_mesh.clear();
    if (!dense.mesh.mesh.triangles.empty()) {
      WriteMeshPly(out / "mesh.ply", dense.mesh.mesh, dense.mesh.colors);
      result.model.surface_mesh = "mesh.ply";
    }
    std::filesystem::create_directories(out / "depth");
    std::vector<std::string> names(dense.depth_maps.size());
    tbb::parallel_for(std::size_t{0}, dense.depth_maps.size(), [&](std::size_t r) {
      char name[32];
      std::snprintf(name, sizeof(name), "depth/%06d.png", dense.depth_maps[r].frame);
      WriteImage(out / name, DepthToMillimetres(dense.depth_maps[r].depth));
      names[r] = name;
    });
    for (std::size_t r = 0; r < names.size(); ++r) result.model.frames[dense.depth_maps[r].frame].depth_map = names[r];
    state->RecordTiming(stage_names::kWriteDense, timer.ElapsedSeconds());
  }

  void Load(const RunInputs& inputs, SceneModel earlier, RunState* state) const override {
    const SceneModel& model = earlier;
    if (!HasLevel1(model)) throw std::runtime_error("levels: has no level 1 result (run with --levels 1 first)");
    PointCloud cloud;
    std::vector<FusedDepthMap> depth_maps;
    ReadLevel1Files(inputs.out, model, &cloud, &depth_maps);  // before anything changes: it may throw
    state->loaded_cloud = std::move(cloud);
    state->depth_maps = std::move(depth_maps);
    SceneModel& into = state->result.model;
    into.frames = model.frames;
    into.point_cloud = model.point_cloud;
    into.surface_mesh = model.surface_mesh;
    into.sparse_points = model.sparse_points;
    into.camera_mask = model.camera_mask;
    into.kinematic_camera_from_camera = model.kinematic_camera_from_camera;
    into.pose_accuracy = model.pose_accuracy;
    TakeStagesOf(*this, model, &into);
  }
};

}  // namespace

const LevelStage& Level1Stage() {
  static const PosesAndCloudStage stage;
  return stage;
}

SceneModel ReadLevel1Model(const std::filesystem::path& out, std::size_t num_frames) {
  const std::filesystem::path file = out / "scene_model.json";
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error(file.string() + ": not found; levels 2 and 3 without level 1 need level 1's outputs in " +
                             out.string() + " (run with --levels 1 first)");
  }
  SceneModel model = ReadSceneModel(file, num_frames);
  if (!HasLevel1(model)) {
    throw std::runtime_error(file.string() + ": levels: has no level 1 result (run with --levels 1 first)");
  }
  return model;
}

Level1Outputs ReadLevel1Outputs(const std::filesystem::path& out, std::size_t num_frames) {
  Level1Outputs level1;
  level1.model = ReadLevel1Model(out, num_frames);
  ReadLevel1Files(out, level1.model, &level1.cloud, &level1.depth_maps);
  return level1;
}

}  // namespace mvf
