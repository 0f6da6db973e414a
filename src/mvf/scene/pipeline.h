// `mvfusion run`: the pipeline from a capture folder to a scene model.
//
// It validates the capture (JSON, every image, every known-object mesh), runs the stages of the
// requested levels, and writes the scene model, the COLMAP text export of the cameras and the
// options used: Level 1 (stages "pose_refinement" or "pose_refinement_colmap" with the COLMAP
// backend, "stereo", "fusion"), Level 2 (stages "depth_refinement", "segmentation", "voting",
// "fitting") and Level 3 (stages "detection", "pose_fusion"); with Levels 2 and 3 in the model,
// primitives that a posed known object explains are dropped. Level 2 without Level 1 in the same
// run reads Level 1's outputs from the output folder; Level 3 without Level 1 uses Level 1's
// refined poses from the output folder when it has them, else the kinematic poses. `stages` in
// the scene model lists the stages that ran, `levels` the levels all of whose stages ran.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/io/scene_model.h"
#include "mvf/objects/object_poses.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/dense_reconstruction.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/scene/cloud_labels.h"
#include "mvf/scene/integration.h"
#include "mvf/scene/planner_exports.h"
#include "mvf/scene/report.h"
#include "mvf/scene/viewer.h"
#include "mvf/shapes/primitive_shapes.h"
#include "mvf/util/progress.h"

namespace mvf {

struct PipelineOptions {
  std::vector<int> levels = {1, 2, 3};  // levels requested, each in {1, 2, 3}, no repeats
  // Level 1 pose refiner: "mvfusion" (ours) or "colmap" (the COLMAP 3.8 CLI, the reference).
  std::string pose_refiner = "mvfusion";
  PoseRefinementOptions pose_refinement;
  ColmapBackendOptions colmap;
  DenseOptions dense;  // Level 1 stereo and fusion
  PrimitiveShapesOptions shapes;  // Level 2
  ObjectPosesOptions objects;     // Level 3
  IntegrationOptions integration;  // known objects win over primitives
  CloudLabelOptions labels;        // OUT/labelled_cloud.ply
  OctoMapOptions octomap;         // OUT/occupancy.bt
  ViewerOptions viewer;           // OUT/index.html
  ReportOptions report;           // OUT/report.html
  // Also write intermediate files to `out`/debug/: Level 2's raw and refined virtual depth maps
  // (16-bit PNG, millimetres) and its per-view instance labels (8-bit PNG, 0 = none); Level 3's
  // per-frame detections (detection files, loadable with objects.detection.detector "files").
  bool debug = false;
  bool Check(std::string* why) const;
};

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options);
// Fields absent keep their defaults; unknown keys throw std::runtime_error naming them.
PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context);

struct PipelineResult {
  SceneModel model;
  std::size_t num_frames = 0;
  std::size_t num_known_objects = 0;
  std::optional<PoseRefinementResult> pose_refinement;  // ours
  std::optional<ColmapBackendResult> colmap;              // the COLMAP backend
  std::optional<DenseResult> dense;                       // Level 1 stereo and fusion
  std::optional<PrimitiveShapesResult> shapes;            // Level 2
  std::optional<ObjectPosesResult> objects;               // Level 3
  std::vector<int> cached_levels;     // levels loaded from `out`/cache/ (stage_cache.h) instead of computed
  int num_primitives_explained = 0;  // Level 2 primitives dropped as known objects of Level 3
  std::optional<CloudLabels> labels;  // per dense-cloud point, with Level 1 and a later level
  std::string BriefReport() const;
};

// The capture's name in titles: its folder's name.
std::string CaptureName(const std::filesystem::path& capture_folder);

// What later levels need from a finished Level 1 in an output folder.
struct Level1Outputs {
  SceneModel model;
  PointCloud cloud;
  std::vector<ObservedDepth> depth_maps;  // the fused depth maps, metres
};
// Reads `model_file` (default `out`/scene_model.json), which must hold Level 1 for `num_frames`
// frames, and its cloud and depth maps (paths relative to `out`). Throws std::runtime_error naming
// the file and the problem.
Level1Outputs ReadLevel1Outputs(const std::filesystem::path& out, std::size_t num_frames,
                                const std::filesystem::path& model_file = {});

// Reads `capture`, writes `out`/scene_model.json, `out`/colmap/, `out`/options.json, the planner
// files, the viewer (index.html) and the report (report.html), and each level's files
// (docs/formats.md), each atomically. With Level 1 in the run, each finished level is recorded in
// `out`/stages.json and `out`/cache/ (stage_cache.h), and a rerun loads the levels whose inputs
// and options did not change. Throws std::runtime_error for bad input (naming the file and the problem), e.g. a
// capture with fewer than 2 frames.
PipelineResult RunPipeline(const std::filesystem::path& capture, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress = {});

}  // namespace mvf
