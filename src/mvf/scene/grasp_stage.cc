// The grasps of the integrated scene, between the integration and the outputs (level_stage.h).
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mvf/grasp/grasps_json.h"
#include "mvf/io/file_stamp.h"
#include "mvf/io/stage_names.h"
#include "mvf/scene/level_stage.h"

namespace mvf {

void PlanSceneGrasps(const RunInputs& inputs, const std::string& key, StageCache* cache, RunState* state) {
  PipelineResult& result = state->result;
  SceneModel& model = result.model;
  if (!model.HasLevel(2) && !model.HasLevel(3)) return;
  const PipelineOptions& options = inputs.options;
  // What the grasps read besides the levels: the integration, the labels of the cloud, their own.
  const std::string grasp_key = HashKey({key, nlohmann::json(options.integration).dump(),
                                         nlohmann::json(options.labels).dump(), nlohmann::json(options.grasps).dump()});
  const std::string name = stage_names::kGrasps;
  if (cache != nullptr && cache->Holds(name, grasp_key)) {
    try {
      result.grasps = ReadGraspPlan(cache->File(name));
      model.stages.push_back(name);
      model.timings_s[name] = result.grasps->seconds;
      spdlog::info("run: the grasps are unchanged since the last run in {}: loaded", inputs.out.string());
      return;
    } catch (const std::runtime_error& error) {
      spdlog::warn("run: the grasps' cache is unusable ({}): computing them", error.what());
    }
  }
  if (cache != nullptr) cache->Forget(name);
  const GraspCloud cloud = result.labels ? GraspCloudOf(state->Cloud(), *result.labels) : GraspCloud{};
  GraspPlan plan = PlanGrasps(model, inputs.known_models, cloud, SceneUp(model, inputs.capture.gravity), options.grasps);
  state->RecordStage(name, plan.seconds);
  spdlog::info("run: {} in {:.2f} s", plan.BriefReport(), plan.seconds);
  if (cache != nullptr) {
    std::filesystem::create_directories(cache->File(name).parent_path());
    WriteGraspPlan(plan, cache->File(name));
    cache->Record(name, grasp_key);
  }
  result.grasps = std::move(plan);
}

}  // namespace mvf
