// Level 3 as a stage of `run`: the known objects' poses by multi-view fusion of per-view
// detections and by the shape detector on Level 1's cloud and depth maps (objects/object_poses.h);
// with --debug, writes the detections it used as detection files in debug/detections/.
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "mvf/io/detection_io.h"
#include "mvf/io/file_stamp.h"
#include "mvf/io/image_io.h"
#include "mvf/io/stage_names.h"
#include "mvf/scene/level_stage.h"
#include "mvf/scene/pipeline.h"
#include "mvf/util/registry_json.h"
#include "mvf/util/threads.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

class KnownObjectsStage final : public LevelStage {
 public:
  int Level() const override { return 3; }

  std::vector<std::string> Stages() const override {
    using namespace stage_names;
    return {kDetection, kPoseFusion, kShapeDetection, kWriteObjects};
  }

  std::string Key(const RunInputs& inputs) const override {
    const PipelineOptions& options = inputs.options;
    std::vector<std::string> parts = OptionsWithStamps(options.objects, options.shapes.refinement.table);
    parts.push_back(std::to_string(options.debug));
    return HashKey(parts);
  }

  void Run(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    std::vector<bool> registered;
    // Level 1's keyframes: the frames between them see what they see.
    for (const SceneFrame& frame : result.model.frames) {
      registered.push_back(frame.registration.registered && frame.registration.keyframe);
    }
    const std::vector<Rigid3d> poses = ModelPoses(result.model);
    // The shape detector's evidence; its table also bounds where the keypoint detector's objects
    // may stand. The table plane's estimation (without Level 2) counts as shape detection.
    Timer evidence_timer;
    const ShapeEvidence evidence =
        MakeShapeEvidence(state->Cloud(), state->depth_maps, inputs.capture.Cameras(), poses, inputs.images,
                          inputs.options.shapes.refinement.table,
                          result.model.HasLevel(2) ? &result.model.table_plane : nullptr, inputs.capture.gravity);
    const double evidence_s = evidence_timer.ElapsedSeconds();
    // What Level 1 found rigid to the camera, or the capture masks, over the whole capture (the
    // scene model's; Level 1 wrote it before this level runs, or an earlier run did), for the
    // keypoint detections.
    cv::Mat camera_mask;
    if (inputs.options.objects.UsesKeypoints() && !result.model.camera_mask.empty()) {
      camera_mask = ReadGreyImage(inputs.out / result.model.camera_mask);
    }
    // The detector and detections made while the levels below ran (pipeline.cc); its setup time
    // is what this level waited for them.
    Timer setup_timer;
    PreparedKeypoints prepared;
    if (state->keypoints_ahead) prepared = state->keypoints_ahead->Take();
    const double waited_s = setup_timer.ElapsedSeconds();
    result.objects = EstimateObjectPoses(inputs.capture, inputs.known_models, inputs.images, poses, registered,
                                         inputs.options.objects, evidence, inputs.progress, &inputs.sift, camera_mask,
                                         std::move(prepared));
    if (state->keypoints_ahead) result.objects->setup_s = waited_s;
    for (const FusedObject& object : result.objects->objects) {
      result.model.objects.push_back({object.name, object.world_from_object, object.score, object.views, object.source});
    }
    if (!result.objects->off_table.empty()) {
      std::string names;
      for (const FusedObject& object : result.objects->off_table) {
        names += (names.empty() ? "" : ", ") + object.name + " (" + object.source + ")";
      }
      spdlog::warn("Level 3: found off the table, not reported (objects.table_margin_m): {}", names);
    }
    if (inputs.options.objects.UsesKeypoints()) {
      state->RecordStage(stage_names::kDetection, result.objects->setup_s + result.objects->detection_s);
      state->RecordStage(stage_names::kPoseFusion, result.objects->fusion_s);
    }
    // The shape detector runs only on Level 1's cloud and a table.
    if (inputs.options.objects.UsesShape() && evidence.Usable()) {
      state->RecordStage(stage_names::kShapeDetection, evidence_s + result.objects->shape.seconds);
    } else if (inputs.options.objects.UsesShape()) {
      const PointCloud& cloud = state->Cloud();
      spdlog::warn("Level 3: no shape detection ({})", cloud.size() == 0        ? "no Level 1 cloud"
                                                       : !cloud.HasNormals() ? "Level 1's cloud has no normals"
                                                                             : "no table plane in Level 1's cloud");
    }
  }

  void Write(const RunInputs& inputs, RunState* state) const override {
    if (!inputs.options.debug) return;
    Timer timer;
    const std::filesystem::path folder = inputs.out / "debug/detections";
    std::filesystem::create_directories(folder);
    const std::vector<CaptureFrame>& frames = inputs.capture.frames;
    tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t f) {
      WriteDetectionFile(DetectionFilePath(folder, frames[f].image), frames[f].image, state->result.objects->detections[f]);
    });
    state->RecordTiming(stage_names::kWriteObjects, timer.ElapsedSeconds());
  }

  void Load(const RunInputs&, SceneModel earlier, RunState* state) const override {
    state->result.model.objects = std::move(earlier.objects);
    TakeStagesOf(*this, earlier, &state->result.model);
  }
};

}  // namespace

KeypointsAhead::KeypointsAhead(const RunInputs& inputs)
    : future_(std::async(std::launch::async, [this, &inputs] {
        LowerThisThreadsPriority();
        tbb::task_arena alone(1);
        return alone.execute([&] {
          return PrepareKeypoints(inputs.capture, inputs.known_models, inputs.images, inputs.options.objects,
                                  &inputs.sift, stop_);
        });
      })) {}

KeypointsAhead::~KeypointsAhead() {
  stop_ = true;
  if (future_.valid()) future_.wait();
}

PreparedKeypoints KeypointsAhead::Take() {
  stop_ = true;
  return future_.get();
}

ShapeEvidence MakeShapeEvidence(const PointCloud& cloud, const std::vector<FusedDepthMap>& depth_maps,
                                const std::vector<Camera>& cameras, const std::vector<Rigid3d>& world_from_camera,
                                const std::vector<cv::Mat>& images, const TablePlaneOptions& table,
                                const std::optional<Eigen::Vector4d>* level2_table,
                                const std::optional<Eigen::Vector3d>& gravity) {
  ShapeEvidence evidence;
  evidence.cloud = &cloud;
  for (const FusedDepthMap& map : depth_maps) {
    const cv::Mat image = images.empty() ? cv::Mat() : images.at(map.frame);
    evidence.views.push_back({cameras.at(map.frame), world_from_camera.at(map.frame), map, image});
  }
  if (cloud.size() == 0) return evidence;
  if (level2_table) {
    if (*level2_table) evidence.table_plane = **level2_table;
  } else if (const std::optional<TablePlane> plane = EstimateTablePlane(cloud, world_from_camera, table, gravity)) {
    evidence.table_plane = plane->plane;
  }
  return evidence;
}

const LevelStage& Level3Stage() {
  static const KnownObjectsStage stage;
  return stage;
}

}  // namespace mvf
