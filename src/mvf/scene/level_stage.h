// The levels of `mvfusion run` as stages (docs/architecture.md, "How run flows"). Each level is
// one LevelStage in a file of its own (level1_stage.cc, level2_stage.cc, level3_stage.cc): it
// knows its stage names, the key of what its result depends on, how to compute itself, how to
// write its files and how to take its part of an earlier scene model back (OUT/cache/,
// stage_cache.h). RunPipeline (pipeline.cc) is a loop over them, then the integration
// (integration.cc) and the run's outputs (run_outputs.cc).
#pragma once

#include <atomic>
#include <filesystem>
#include <future>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/sift.h"
#include "mvf/io/capture.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/object_poses.h"
#include "mvf/scene/pipeline_options.h"
#include "mvf/scene/run_result.h"
#include "mvf/scene/stage_cache.h"
#include "mvf/shapes/depth_refinement.h"
#include "mvf/util/progress.h"

namespace mvf {

// What every stage reads: the capture, what the run loaded once for all levels, the options.
struct RunInputs {
  const Capture& capture;
  const std::vector<ObjectModel>& known_models;  // every known object's mesh, in capture order
  const std::vector<cv::Mat>& images;  // decoded when Level 1 or 3 runs, else empty
  const SharedSift& sift;              // SIFT passes shared by Level 1 and Level 3's detector
  const PipelineOptions& options;
  const std::filesystem::path& out;
  const ProgressCallback& progress;
};

// Level 3's keypoint detector and its first detections (objects/object_poses.h's
// PrepareKeypoints), made on a thread of its own at the lowest priority (util/threads.h) in an
// arena of its own (TBB's workers, at normal priority, would leave the levels' loops for its
// parallel ones) while the levels below run: on what Level 1 leaves of the two cores, its
// adjustment being single-threaded. Destroying it stops the detections and waits for the thread.
class KeypointsAhead {
 public:
  explicit KeypointsAhead(const RunInputs& inputs);
  ~KeypointsAhead();
  KeypointsAhead(const KeypointsAhead&) = delete;
  KeypointsAhead& operator=(const KeypointsAhead&) = delete;
  // Stops the detections (the frame under way is finished) and returns what was made; rethrows
  // what making the detector threw. Once.
  PreparedKeypoints Take();

 private:
  std::atomic<bool> stop_{false};
  std::future<PreparedKeypoints> future_;
};

// The frames' poses in `model` (kinematic until Level 1 refines them).
std::vector<Rigid3d> ModelPoses(const SceneModel& model);

// What the levels hand on: the result (with the scene model) and Level 1's cloud and fused depth
// maps, computed in this run or read from OUT.
struct RunState {
  PipelineResult result;
  // Level 3's keypoint detector and first detections, being made while the levels below run
  // when this run computes Level 1 and Level 3 with a keypoint detector (null otherwise); Level 3
  // takes them. Owned by pipeline.cc's RunLevelsAndWrite.
  KeypointsAhead* keypoints_ahead = nullptr;
  PointCloud loaded_cloud;  // Level 1's cloud when it was read from OUT
  std::vector<FusedDepthMap> depth_maps;
  // Level 1's cloud: computed in this run, else read from OUT (empty without Level 1).
  const PointCloud& Cloud() const { return result.dense ? result.dense->cloud : loaded_cloud; }
  // Records a stage that ran: in the model's `stages` and `timings_s`, and in the result's list.
  void RecordStage(std::string_view stage, double seconds);
  // Records a bookkeeping entry (validating, writing): in `timings_s` and the result's list only.
  void RecordTiming(std::string_view entry, double seconds);
};

class LevelStage {
 public:
  virtual ~LevelStage() = default;
  virtual int Level() const = 0;
  // Its stages and timing entries (stage_names.h), as the scene model names them.
  virtual std::vector<std::string> Stages() const = 0;
  // What its result depends on besides the capture, the program and the levels below (the caller
  // adds those): the options it reads and the files its backends read besides the capture
  // (util/registry_json.h's OptionsWithStamps: every backend chosen in those options).
  virtual std::string Key(const RunInputs& inputs) const = 0;
  // Computes the level into `state` (its part of the scene model, its stages and timings). The
  // run marks the level done in the model's `levels` once Run and Write have both returned.
  virtual void Run(const RunInputs& inputs, RunState* state) const = 0;
  // Writes its files into OUT and names them in the scene model.
  virtual void Write(const RunInputs& inputs, RunState* state) const = 0;
  // Takes its part of `earlier` (a model of an earlier run: OUT/cache/ or OUT/scene_model.json)
  // into `state`, reading its files from OUT; its stages and timings come along. Throws
  // std::runtime_error when they cannot be read.
  virtual void Load(const RunInputs& inputs, SceneModel earlier, RunState* state) const = 0;
};

// The three levels, in the order they run.
const LevelStage& Level1Stage();
const LevelStage& Level2Stage();
const LevelStage& Level3Stage();
const std::vector<const LevelStage*>& LevelStages();

// Moves `earlier`'s stages and timing entries that belong to `stage` into `model`, and adds its
// level to `model.levels` (for LevelStage::Load).
void TakeStagesOf(const LevelStage& stage, const SceneModel& earlier, SceneModel* model);

// Known objects win over primitives (integration.h): Level 2's solids that a posed known object
// explains move from `primitives` to `explained_primitives`.
void IntegrateLevels(const RunInputs& inputs, RunState* state);

// What explains each point of Level 1's cloud in the integrated model (integration/cloud_labels.h),
// into the result's `labels`: with Level 1 and a later level in the model.
void LabelIntegratedCloud(const RunInputs& inputs, RunState* state);

// The grasps of the integrated scene (grasp/grasp_planner.h) into the result's `grasps`, where the
// model has Level 2 or 3: against the table, the other objects and the cloud's points that no
// object explains (LabelIntegratedCloud first). With `cache`, loaded from it where `key` (what the
// levels' results depend on) and the options the grasps read match, and recorded in it otherwise.
void PlanSceneGrasps(const RunInputs& inputs, const std::string& key, StageCache* cache, RunState* state);

// Everything `run` writes after the levels (docs/formats.md): primitives.ply, colmap/, the
// planner files, options.json, labelled_cloud.ply, grasps.json and moveit_grasps.json,
// index.html, report.html and, last, scene_model.json, each atomically.
void WriteRunOutputs(const RunInputs& inputs, RunState* state);

}  // namespace mvf
