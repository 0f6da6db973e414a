// `mvfusion run`: the pipeline from a capture folder to a scene model.
//
// It validates the capture (JSON, every image, every known-object mesh), runs the stages of the
// requested levels (level_stage.h; their names in stage_names.h), and writes the scene model, the
// COLMAP text export of the cameras and the options used: Level 1 (stages "pose_refinement", or
// "pose_refinement_NAME" with another pose refiner, "stereo", "fusion"), Level 2 (stages
// "depth_refinement", "segmentation", "voting", "fitting") and Level 3 (stages "detection",
// "pose_fusion", "shape_detection"); with Levels 2 and 3 in the model, primitives that a posed known object explains
// are dropped. Level 2 without Level 1 in the same
// run reads Level 1's outputs from the output folder; Level 3 without Level 1 uses Level 1's
// refined poses from the output folder when it has them, else the kinematic poses. `stages` in
// the scene model lists the stages that ran, `levels` the levels all of whose stages ran.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/point_cloud.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/shape_detector.h"
#include "mvf/scene/pipeline_options.h"
#include "mvf/scene/run_result.h"
#include "mvf/shapes/depth_refinement.h"
#include "mvf/util/progress.h"

namespace mvf {

// What later levels need from a finished Level 1 in an output folder.
struct Level1Outputs {
  SceneModel model;
  PointCloud cloud;
  std::vector<FusedDepthMap> depth_maps;  // the fused depth maps, metres
};
// Reads `out`/scene_model.json, which must hold Level 1 for `num_frames` frames. Throws
// std::runtime_error naming the file and the problem (missing, unreadable, without Level 1).
SceneModel ReadLevel1Model(const std::filesystem::path& out, std::size_t num_frames);
// The same model and its cloud and depth maps (paths relative to `out`).
Level1Outputs ReadLevel1Outputs(const std::filesystem::path& out, std::size_t num_frames);

// What Level 3's shape detector reads of Level 1 (objects/shape_detector.h): its cloud, its fused
// depth maps with the cameras, poses and images (BGR; may be empty) of their frames (each per
// capture frame), and the table plane: `level2_table` where Level 2 ran on this cloud (the one
// it found, or none), otherwise estimated from the cloud as Level 2 estimates it (`table`, with
// the capture's `gravity` where it states one; none when none qualifies), so that Level 3 does not depend on Level 2 and the scene has one table.
// `cloud` is referenced and the maps shared, not copied.
ShapeEvidence MakeShapeEvidence(const PointCloud& cloud, const std::vector<FusedDepthMap>& depth_maps,
                                const std::vector<Camera>& cameras, const std::vector<Rigid3d>& world_from_camera,
                                const std::vector<cv::Mat>& images, const TablePlaneOptions& table,
                                const std::optional<Eigen::Vector4d>* level2_table = nullptr,
                                const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

// Reads `capture`, writes `out`/scene_model.json, `out`/colmap/, `out`/options.json, the planner
// files, the viewer (index.html) and the report (report.html), and each level's files
// (docs/formats.md), each atomically. With Level 1 in the run, each finished level is recorded in
// `out`/stages.json and `out`/cache/ (stage_cache.h), and a rerun loads the levels whose inputs
// and options did not change. Throws std::runtime_error for bad input (naming the file and the problem), e.g. a
// capture with fewer than 2 frames.
PipelineResult RunPipeline(const std::filesystem::path& capture, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress = {});

}  // namespace mvf
