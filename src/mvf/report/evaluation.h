// Evaluation of a run against the capture's ground truth, as a library: one function computes a
// typed result that `eval`, `demo`, the report and the benchmarks all read; eval.json is its
// JSON (docs/formats.md). The pipeline never calls it (it reads groundtruth.json).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/detection_rate.h"
#include "mvf/eval/point_cloud_metrics.h"
#include "mvf/eval/pose_metrics.h"
#include "mvf/eval/primitive_metrics.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"

namespace mvf {

// Camera poses against the truth: rotation angles (deg) and centre distances (m).
struct CameraPoseErrors {
  std::string key;    // eval.json's: kinematic_absolute, model_absolute, model_aligned, limit_absolute, ...
  std::string label;  // the table's
  ErrorStats rotation_deg, translation_m;
};

// The fused depth maps against the rendered true depth (generated captures).
struct DepthMapEvaluation {
  int maps = 0;
  ErrorStats errors_m;
  double within_5mm = 0;    // share of the compared pixels, higher is better
  double completeness = 0;  // share of the true depth's pixels that got a depth, higher is better
};

struct CloudEvaluation {
  std::string name;  // "dense cloud (absolute)", "sparse points (Sim3-aligned)", ...
  std::vector<FScore> scores;  // at 2, 5, 10 and 25 mm
};

struct PrimitiveEvaluation {
  PrimitiveMetrics metrics;
  std::vector<Primitive::Type> true_types, predicted_types;  // of the truth's and the model's primitives
};

struct ObjectEvaluation {
  PoseMetrics metrics;  // ADD (ADD-S for symmetric objects)
  std::vector<std::string> true_names;  // of the truth's objects
  std::vector<SceneObject> predicted;   // the model's objects
};

struct SceneEvaluation {
  std::size_t num_frames = 0;
  std::vector<CameraPoseErrors> cameras;  // the kinematic input, the model, its alignment, the information limits
  std::optional<DepthMapEvaluation> depth_maps;  // where the capture has true depth
  std::vector<CloudEvaluation> clouds;           // where it has a true surface
  std::optional<PrimitiveEvaluation> primitives;  // with Level 2 in the model
  std::optional<ObjectEvaluation> objects;        // with Level 3 and true objects
  std::optional<DetectionRates> detection_rates;  // with Level 2 or 3
};

// What an evaluation reads, once: the capture, its ground truth, the run's scene model and dense
// cloud, and the known objects' models.
struct EvaluationInputs {
  std::filesystem::path out;  // the run's output folder
  Capture capture;
  GroundTruth truth;
  SceneModel model;
  PointCloud cloud;  // the model's point_cloud; empty without Level 1
  std::vector<ObjectModel> known_models;
};

// Reads them from `capture_folder` and `out`. Throws std::runtime_error naming the file for a
// missing or bad file.
EvaluationInputs ReadEvaluationInputs(const std::filesystem::path& capture_folder, const std::filesystem::path& out);

// The run against the ground truth (reading the run's files that the model names). Writes
// nothing.
SceneEvaluation EvaluateScene(const EvaluationInputs& inputs);

// The tables `mvfusion eval` prints (plain text).
std::string EvaluationTables(const SceneEvaluation& evaluation);

// eval.json's content.
nlohmann::json EvaluationToJson(const SceneEvaluation& evaluation);

// Writes `out`/eval.json and rewrites `out`/index.html (with the true solids) and
// `out`/report.html (with the evaluation), each atomically.
void WriteEvaluation(const EvaluationInputs& inputs, const SceneEvaluation& evaluation);

}  // namespace mvf
