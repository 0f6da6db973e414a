// Level 3 as a stage of `run`: the known objects' poses by multi-view fusion of per-view
// detections; with --debug, writes the detections it used as detection files in
// debug/detections/.
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "mvf/io/detection_io.h"
#include "mvf/io/file_stamp.h"
#include "mvf/scene/level_stage.h"
#include "mvf/scene/stage_names.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

class KnownObjectsStage final : public LevelStage {
 public:
  int Level() const override { return 3; }

  std::vector<std::string> Stages() const override {
    using namespace stage_names;
    return {kDetection, kPoseFusion, kWriteObjects};
  }

  std::string Key(const RunInputs& inputs) const override {
    const PipelineOptions& options = inputs.options;
    return HashKey({nlohmann::json(options.objects).dump(), options.objects.detection.Stamp(),
                    std::to_string(options.debug)});
  }

  void Run(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    std::vector<bool> registered;
    for (const SceneFrame& frame : result.model.frames) registered.push_back(frame.registration.registered);
    result.objects = EstimateObjectPoses(inputs.capture, inputs.known_models, inputs.images, ModelPoses(result.model), registered,
                                         inputs.options.objects, inputs.progress, &inputs.sift);
    for (const FusedObject& object : result.objects->fusion.objects) {
      result.model.objects.push_back({object.name, object.world_from_object, object.score, object.views});
    }
    state->RecordStage(stage_names::kDetection, result.objects->setup_s + result.objects->detection_s);
    state->RecordStage(stage_names::kPoseFusion, result.objects->fusion_s);
    result.model.levels.push_back(3);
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

const LevelStage& Level3Stage() {
  static const KnownObjectsStage stage;
  return stage;
}

}  // namespace mvf
