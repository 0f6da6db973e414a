#include "mvf/scene/level_stage.h"

#include <algorithm>

namespace mvf {

std::vector<Rigid3d> ModelPoses(const SceneModel& model) {
  std::vector<Rigid3d> poses;
  for (const SceneFrame& frame : model.frames) poses.push_back(frame.world_from_camera);
  return poses;
}

void RunState::RecordStage(std::string_view stage, double seconds) {
  result.model.stages.emplace_back(stage);
  RecordTiming(stage, seconds);
}

void RunState::RecordTiming(std::string_view entry, double seconds) {
  result.model.timings_s[std::string(entry)] = seconds;
  result.timings.emplace_back(entry, seconds);
}

const std::vector<const LevelStage*>& LevelStages() {
  static const std::vector<const LevelStage*> stages = {&Level1Stage(), &Level2Stage(), &Level3Stage()};
  return stages;
}

void TakeStagesOf(const LevelStage& stage, const SceneModel& earlier, SceneModel* model) {
  const std::vector<std::string> names = stage.Stages();
  const auto owns = [&](const std::string& name) { return std::find(names.begin(), names.end(), name) != names.end(); };
  for (const std::string& name : earlier.stages) {
    if (owns(name)) model->stages.push_back(name);
  }
  for (const auto& [name, seconds] : earlier.timings_s) {
    if (owns(name)) model->timings_s[name] = seconds;
  }
  model->levels.push_back(stage.Level());
}

}  // namespace mvf
