#include "mvf/scene/pipeline.h"

#include <algorithm>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
#include "mvf/util/check.h"
#include "mvf/util/timer.h"

namespace mvf {

bool PipelineOptions::Check(std::string* why) const {
  std::vector<int> sorted = levels;
  std::sort(sorted.begin(), sorted.end());
  const bool ok = std::all_of(levels.begin(), levels.end(), [](int l) { return l >= 1 && l <= 3; }) &&
                  std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  if (!ok && why) *why = "levels must be distinct values among 1, 2, 3";
  return ok;
}

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options) {
  return {{"levels", options.levels}};
}

PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context) {
  RejectUnknownKeys(json, PipelineOptionsToJson(PipelineOptions()), context);
  PipelineOptions options;
  try {
    if (json.contains("levels")) options.levels = json.at("levels").get<std::vector<int>>();
  } catch (const nlohmann::json::exception& error) {
    throw std::runtime_error(context + ": " + error.what());
  }
  return options;
}

std::string PipelineResult::BriefReport() const {
  std::ostringstream text;
  text << num_frames << " frames, " << num_known_objects << " known objects";
  if (!levels_not_available.empty()) {
    text << "; levels not in this build yet:";
    for (int level : levels_not_available) text << " " << level;
    text << " (poses are the kinematic ones)";
  }
  return text.str();
}

PipelineResult RunPipeline(const std::filesystem::path& capture_folder, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  PipelineResult result;
  Timer timer;
  const Capture capture = ReadCapture(capture_folder);
  if (capture.frames.size() < 2) {
    throw std::runtime_error((capture.folder / "scene.json").string() +
                             ": frames: a reconstruction needs at least 2 frames, got " +
                             std::to_string(capture.frames.size()));
  }
  // Every known-object mesh must load (the detectors of Level 3 need them).
  std::vector<std::string> mesh_errors(capture.objects.size());
  tbb::parallel_for(std::size_t{0}, capture.objects.size(), [&](std::size_t j) {
    try {
      ReadMesh(capture.MeshPath(j));
    } catch (const std::runtime_error& error) {
      mesh_errors[j] = error.what();
    }
  });
  for (const std::string& error : mesh_errors) {
    if (!error.empty()) throw std::runtime_error(error);
  }
  result.num_frames = capture.frames.size();
  result.num_known_objects = capture.objects.size();
  result.model.timings_s["validate"] = timer.ElapsedSeconds();
  if (progress) progress("validate", 1, 1);

  result.levels_not_available = options.levels;
  std::sort(result.levels_not_available.begin(), result.levels_not_available.end());
  for (int level : result.levels_not_available) {
    spdlog::warn("run: level {} is not part of this build yet", level);
  }

  timer.Restart();
  for (const CaptureFrame& frame : capture.frames) {
    result.model.frames.push_back({frame.image, frame.world_from_camera});
  }
  WriteColmapText(ColmapModelFromFrames(capture.frames), out / "colmap");
  WriteJsonAtomically(out / "options.json", PipelineOptionsToJson(options));
  result.model.timings_s["write"] = timer.ElapsedSeconds();
  WriteSceneModel(result.model, out / "scene_model.json");
  return result;
}

}  // namespace mvf
