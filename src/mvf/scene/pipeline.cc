#include "mvf/scene/pipeline.h"

#include <algorithm>
#include <optional>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mvf/io/capture.h"
#include "mvf/io/stage_names.h"
#include "mvf/scene/level_stage.h"
#include "mvf/scene/stage_cache.h"
#include "mvf/util/check.h"
#include "mvf/util/timer.h"
#include "mvf/util/version.h"

namespace mvf {

namespace {

// Whether `out` holds a scene model with Level 1 (of `num_frames` frames; another count throws).
bool HoldsLevel1(const std::filesystem::path& out, std::size_t num_frames) {
  const std::filesystem::path file = out / "scene_model.json";
  return std::filesystem::exists(file) && ReadSceneModel(file, num_frames).HasLevel(1);
}

// Later levels run without Level 1 build on the earlier run in `out`: its Level 1, and its Level 2
// when `keep_level2` (only Level 3 runs, so Level 3 and the primitives it explains are redone).
void LoadEarlierLevels(const RunInputs& inputs, bool keep_level2, RunState* state) {
  SceneModel earlier = ReadLevel1Model(inputs.out, inputs.capture.frames.size());
  Level1Stage().Load(inputs, earlier, state);
  if (keep_level2 && earlier.HasLevel(2)) {
    earlier.primitives.insert(earlier.primitives.end(), earlier.explained_primitives.begin(),
                              earlier.explained_primitives.end());
    Level2Stage().Load(inputs, std::move(earlier), state);
  }
}

// Loads `stage` from `out`/cache/ when its key matches (stage_cache.h); false when it must be
// computed.
bool LoadCached(const LevelStage& stage, const std::string& key, const StageCache& cache, const RunInputs& inputs,
                RunState* state) {
  const std::string name = "level" + std::to_string(stage.Level());
  if (!cache.Holds(name, key)) return false;
  try {
    stage.Load(inputs, ReadSceneModel(cache.File(name), inputs.capture.frames.size()), state);
  } catch (const std::runtime_error& error) {
    spdlog::warn("run: level {}'s cache is unusable ({}): computing it", stage.Level(), error.what());
    return false;
  }
  state->result.cached_levels.push_back(stage.Level());
  spdlog::info("run: level {} is unchanged since the last run in {}: loaded", stage.Level(), inputs.out.string());
  return true;
}

// The levels in order (each loaded from `inputs.out`/cache/ when its key matches), the
// integration and the outputs. `written` gets each level as its files are written.
void RunLevelsAndWrite(const RunInputs& inputs, RunState* state_pointer, std::vector<int>* written) {
  RunState& state = *state_pointer;
  PipelineResult& result = state.result;
  const Capture& capture = inputs.capture;
  const PipelineOptions& options = inputs.options;
  const std::filesystem::path& out = inputs.out;
  const bool level1 = options.Requests(1);
  // Levels run with Level 1 are resumable (stage_cache.h): each level's key covers the program,
  // the capture's files, the options it reads and the key of Level 1; a level whose key matches is
  // loaded from `out`/cache/ instead of computed. Levels run without Level 1 build on `out` as it is.
  StageCache cache(out);
  const std::string run_key = HashKey({std::string(ProgramVersion()), std::string(BuildId()), CaptureFingerprint(capture)});
  std::string level1_key;
  std::vector<std::pair<const LevelStage*, std::string>> levels;  // the requested ones, with their keys
  std::vector<std::string> level_keys;
  for (const LevelStage* stage : LevelStages()) {
    if (!options.Requests(stage->Level())) continue;
    const std::string key = HashKey({stage->Level() == 1 ? run_key : level1_key, stage->Key(inputs)});
    if (stage->Level() == 1) level1_key = key;
    levels.emplace_back(stage, key);
    level_keys.push_back(key);
  }
  // Level 3's keypoint detector and first detections need nothing the levels below compute (the
  // templates come from the models, the detections from Level 1's SIFT passes as they exist),
  // so they are made while those levels run (KeypointsAhead), where Level 1 runs: without it
  // Level 3 comes at once, and would wait for a detector made on one core (`--levels 3`: setup
  // 0.88 -> 1.46 s). Declared before the levels run, so that its destructor stops and waits for
  // the thread whichever way this function is left.
  std::optional<KeypointsAhead> keypoints_ahead;
  if (level1 && options.Requests(3) && options.objects.UsesKeypoints() &&
      !cache.Holds("level1", levels.front().second) && !cache.Holds("level3", levels.back().second)) {
    state.keypoints_ahead = &keypoints_ahead.emplace(inputs);
  }
  for (const auto& [stage, key] : levels) {
    if (level1 && LoadCached(*stage, key, cache, inputs, &state)) continue;
    // Forgotten until it is done again, so that a run stopped halfway does not trust it.
    const std::string name = "level" + std::to_string(stage->Level());
    cache.Forget(name);
    stage->Run(inputs, &state);
    stage->Write(inputs, &state);
    result.model.levels.push_back(stage->Level());  // done: computed and written
    written->push_back(stage->Level());
    if (level1) {
      std::filesystem::create_directories(cache.File(name).parent_path());
      WriteSceneModel(result.model, cache.File(name));
      cache.Record(name, key);
    }
  }
  IntegrateLevels(inputs, &state);
  LabelIntegratedCloud(inputs, &state);
  PlanSceneGrasps(inputs, HashKey(level_keys), level1 ? &cache : nullptr, &state);
  WriteRunOutputs(inputs, &state);
}

}  // namespace

PipelineResult RunPipeline(const std::filesystem::path& capture_folder, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress) {
  THROW_CHECK_OPTIONS(options);
  RunState state;
  PipelineResult& result = state.result;
  Timer timer;
  const bool level1 = options.Requests(1);
  // Levels 1 and 3 decode every image anyway, with the same checks: read them once.
  const bool decode = level1 || options.Requests(3);
  const Capture capture = ReadCapture(capture_folder, {.check_images = !decode});
  if (capture.frames.size() < 2) {
    throw std::runtime_error((capture.folder / "scene.json").string() +
                             ": frames: a reconstruction needs at least 2 frames, got " +
                             std::to_string(capture.frames.size()));
  }
  if (options.Requests(3) && options.objects.UsesKeypoints()) CheckDetectorInputs(options.objects.detection, capture);
  // Every known-object mesh must load; Level 3, the integration and the planner exports use them.
  const std::vector<ObjectModel> known_models = LoadObjectModels(capture);
  std::vector<cv::Mat> images;
  if (decode) images = ReadCaptureImages(capture);
  result.num_frames = capture.frames.size();
  result.num_known_objects = capture.objects.size();
  state.RecordTiming(stage_names::kValidate, timer.ElapsedSeconds());
  if (progress) progress(stage_names::kValidate, 1, 1);

  for (const CaptureFrame& frame : capture.frames) {
    result.model.frames.push_back({frame.image, frame.world_from_camera, std::nullopt, "", {}});
  }
  // Level 1's matching and Level 3's textured detector each want SIFT features of every image:
  // one pass per image serves both (geometry/sift.h), made when the first of them asks. Where
  // they downscale images to different sizes, Level 3 makes its own.
  std::optional<SiftRequest> sift_request;
  if (level1) sift_request = PoseRefinerImageSift(options.pose_refiner);
  if (const std::optional<SiftRequest> detector = ImageSiftRequest(options.objects.detection); detector && options.Requests(3)) {
    if (!sift_request) {
      sift_request = *detector;
    } else if (sift_request->CanShare(*detector)) {
      sift_request = sift_request->Covering(*detector);
    }
  }
  const SharedSift sift(images, sift_request.value_or(SiftRequest()));
  const RunInputs inputs{capture, known_models, images, sift, options, out, progress};

  // Later levels on their own build on Level 1 in `out`: Level 2 needs it; Level 3 alone uses its
  // poses when it is there and the kinematic ones otherwise. A run with Level 1 never reads `out`.
  const bool level3_alone = !level1 && !options.Requests(2) && options.Requests(3);
  if (!level1 && (options.Requests(2) || (level3_alone && HoldsLevel1(out, capture.frames.size())))) {
    LoadEarlierLevels(inputs, !options.Requests(2), &state);
  } else if (level3_alone) {
    spdlog::info("run: no level 1 in {}: level 3 uses the kinematic poses", out.string());
  }
  std::filesystem::create_directories(out);
  std::vector<int> written;
  try {
    RunLevelsAndWrite(inputs, &state, &written);
  } catch (const std::runtime_error& error) {
    if (written.empty()) throw;  // nothing of this run's is in OUT yet
    // A failure after a level's files were written leaves them; scene_model.json, written last,
    // says whether a run finished, and the error says what OUT holds.
    std::string levels;
    for (const int level : written) levels += (levels.empty() ? "" : ", ") + std::to_string(level);
    std::string held = "this run wrote the files of level " + levels + "; OUT/scene_model.json " +
                       (std::filesystem::exists(out / "scene_model.json") ? "is an earlier run's" : "was not written");
    if (level1) held += "; a rerun resumes from the levels recorded in OUT/stages.json";
    throw std::runtime_error(std::string(error.what()) + " (OUT is incomplete: " + held + ")");
  }
  return std::move(state.result);
}

}  // namespace mvf
