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

// Option (de)serialisation; the macros need the types' namespace.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FeatureOptions, max_features, contrast_threshold)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PairSelectionOptions, max_partners, max_view_angle_deg, min_baseline_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MatchingOptions, max_ratio, epipolar_band_px, ransac_threshold_px,
                                                min_inliers, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TriangulationOptions, min_angle_deg, max_reprojection_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(BundleAdjustmentOptions, prior_rotation_sigma_deg,
                                                prior_translation_sigma_m, estimate_hand_eye, loss_scale_px,
                                                max_iterations, num_threads)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PoseRefinementOptions, features, pairs, matching, triangulation,
                                                bundle_adjustment, max_final_reprojection_px, max_correction_sigmas,
                                                max_hand_eye_rotation_deg, max_hand_eye_translation_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ColmapBackendOptions, executable, matcher, sequential_overlap,
                                                num_threads)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PipelineOptions, levels, pose_refiner, pose_refinement, colmap)

bool PipelineOptions::Check(std::string* why) const {
  std::vector<int> sorted = levels;
  std::sort(sorted.begin(), sorted.end());
  const bool ok = std::all_of(levels.begin(), levels.end(), [](int l) { return l >= 1 && l <= 3; }) &&
                  std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  if (!ok) {
    if (why) *why = "levels must be distinct values among 1, 2, 3";
    return false;
  }
  std::string sub;
  if (pose_refiner != "mvfusion" && pose_refiner != "colmap") {
    if (why) *why = "pose_refiner must be mvfusion or colmap";
    return false;
  }
  if (!pose_refinement.Check(&sub)) {
    if (why) *why = "pose_refinement." + sub;
    return false;
  }
  if (!colmap.Check(&sub)) {
    if (why) *why = "colmap." + sub;
    return false;
  }
  return true;
}

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options) { return options; }

PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context) {
  RejectUnknownKeys(json, PipelineOptionsToJson(PipelineOptions()), context);
  try {
    return json.get<PipelineOptions>();
  } catch (const nlohmann::json::exception& error) {
    throw std::runtime_error(context + ": " + error.what());
  }
}

std::string PipelineResult::BriefReport() const {
  std::ostringstream text;
  text << num_frames << " frames, " << num_known_objects << " known objects";
  if (pose_refinement) text << "; pose refinement: " << pose_refinement->BriefReport();
  if (colmap) {
    text << "; COLMAP backend: " << colmap->num_registered << " frames registered in " << colmap->seconds << " s";
  }
  if (!levels_not_available.empty()) {
    text << "; levels not (completely) in this build yet:";
    for (int level : levels_not_available) text << " " << level;
  }
  return text.str();
}

namespace {

// Level 1 poses from the COLMAP backend (one shared camera needed).
void RefineWithColmap(const Capture& capture, const std::vector<Rigid3d>& kinematic,
                      const ColmapBackendOptions& options, const std::filesystem::path& out, PipelineResult* result) {
  std::vector<std::string> names;
  for (const CaptureFrame& frame : capture.frames) {
    if (frame.has_own_camera) {
      throw std::runtime_error((capture.folder / "scene.json").string() +
                               ": the COLMAP backend needs one shared camera, and a frame has its own");
    }
    names.push_back(frame.image);
  }
  result->colmap = RefinePosesWithColmap(capture.folder, names, capture.camera, kinematic, out / "colmap_backend", options);
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    result->model.frames[i].world_from_camera = result->colmap->world_from_camera[i];
  }
}

// Level 1 poses, hand-eye offset, sparse points and depth ranges from our refinement.
void RefineWithOurs(const Capture& capture, const std::vector<Rigid3d>& kinematic,
                    const PoseRefinementOptions& options, const std::filesystem::path& out,
                    const ProgressCallback& progress, PipelineResult* result) {
  const std::vector<cv::Mat> images = ReadCaptureImages(capture);
  std::vector<Camera> cameras;
  for (const CaptureFrame& frame : capture.frames) cameras.push_back(frame.camera);
  result->pose_refinement = RefinePoses(images, cameras, kinematic, options, progress);
  const PoseRefinementResult& refined = *result->pose_refinement;
  if (refined.status != PoseRefinementResult::Status::kSuccess) {
    throw std::runtime_error((capture.folder / "scene.json").string() + ": pose refinement failed: " +
                             refined.status_message);
  }
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    result->model.frames[i].world_from_camera = refined.world_from_camera[i];
    if (refined.depth_ranges[i].second > 0) result->model.frames[i].depth_range = refined.depth_ranges[i];
  }
  result->model.kinematic_camera_from_camera = refined.kinematic_camera_from_camera;
  if (!refined.sparse_points.points.empty()) {
    WritePointCloudPly(out / "sparse_points.ply", refined.sparse_points);
    result->model.sparse_points = "sparse_points.ply";
  }
}

}  // namespace

PipelineResult RunPipeline(const std::filesystem::path& capture_folder, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  PipelineResult result;
  Timer timer;
  const bool level1 = std::find(options.levels.begin(), options.levels.end(), 1) != options.levels.end();
  // Our refiner decodes every image anyway, with the same checks: read them once.
  const Capture capture =
      ReadCapture(capture_folder, {.check_images = !(level1 && options.pose_refiner == "mvfusion")});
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

  for (const CaptureFrame& frame : capture.frames) {
    result.model.frames.push_back({frame.image, frame.world_from_camera, std::nullopt});
  }
  if (level1) {
    timer.Restart();
    std::vector<Rigid3d> kinematic;
    for (const CaptureFrame& frame : capture.frames) kinematic.push_back(frame.world_from_camera);
    const std::string stage = options.pose_refiner == "colmap" ? "pose_refinement_colmap" : "pose_refinement";
    if (options.pose_refiner == "colmap") {
      RefineWithColmap(capture, kinematic, options.colmap, out, &result);
    } else {
      RefineWithOurs(capture, kinematic, options.pose_refinement, out, progress, &result);
    }
    result.model.stages.push_back(stage);
    result.model.timings_s[stage] = timer.ElapsedSeconds();
  }
  // Level 1's dense stereo and fusion, and Levels 2 and 3, are not part of this build yet.
  result.levels_not_available = options.levels;
  std::sort(result.levels_not_available.begin(), result.levels_not_available.end());
  for (int level : result.levels_not_available) {
    spdlog::warn("run: level {} is not (completely) part of this build yet", level);
  }

  timer.Restart();
  std::vector<CaptureFrame> refined_frames = capture.frames;
  for (std::size_t i = 0; i < refined_frames.size(); ++i) {
    refined_frames[i].world_from_camera = result.model.frames[i].world_from_camera;
  }
  WriteColmapText(ColmapModelFromFrames(refined_frames), out / "colmap");
  WriteJsonAtomically(out / "options.json", PipelineOptionsToJson(options));
  result.model.timings_s["write"] = timer.ElapsedSeconds();
  WriteSceneModel(result.model, out / "scene_model.json");
  return result;
}

}  // namespace mvf
