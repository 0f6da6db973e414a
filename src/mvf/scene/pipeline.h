// `mvfusion run`: the pipeline from a capture folder to a scene model.
//
// Today it validates the capture (JSON, every image, every known-object mesh) and writes the
// scene model with the kinematic poses, the COLMAP text export of the cameras and the options
// used. Levels 1-3 (refined poses and dense cloud, primitives, known-object poses) plug in here
// as they land; `levels` in the scene model lists the levels that actually produced it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/io/scene_model.h"
#include "mvf/util/progress.h"

namespace mvf {

struct PipelineOptions {
  std::vector<int> levels = {1, 2, 3};  // levels requested, each in {1, 2, 3}, no repeats
  bool Check(std::string* why) const;
};

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options);
// Fields absent keep their defaults; unknown keys throw std::runtime_error naming them.
PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context);

struct PipelineResult {
  SceneModel model;
  std::size_t num_frames = 0;
  std::size_t num_known_objects = 0;
  std::vector<int> levels_not_available;  // requested but not part of this build yet
  std::string BriefReport() const;
};

// Reads `capture`, writes `out`/scene_model.json, `out`/colmap/ and `out`/options.json, each
// atomically. Throws std::runtime_error for bad input (naming the file and the problem), e.g. a
// capture with fewer than 2 frames.
PipelineResult RunPipeline(const std::filesystem::path& capture, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress = {});

}  // namespace mvf
