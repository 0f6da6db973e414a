#include "mvf/scene/pipeline.h"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/geometry/sift.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/detection_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/scene/html.h"
#include "mvf/scene/report.h"
#include "mvf/scene/stage_cache.h"
#include "mvf/scene/viewer.h"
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
                                                prior_translation_sigma_m, estimate_hand_eye,
                                                hand_eye_prior_rotation_deg, hand_eye_prior_translation_m,
                                                loss_scale_px, max_iterations, num_threads)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PoseRefinementOptions, features, pairs, matching, triangulation,
                                                bundle_adjustment, max_final_reprojection_px, max_correction_sigmas,
                                                max_hand_eye_rotation_deg, max_hand_eye_translation_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ColmapBackendOptions, executable, matcher, sequential_overlap,
                                                num_threads)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(KeyframeOptions, min_baseline_m, min_rotation_deg, max_keyframes)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SourceViewOptions, max_source_views, preferred_angle_deg,
                                                sigma_below_deg, sigma_above_deg, min_score)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PlaneSweepOptions, num_hypotheses, interval_ratios, window_radius,
                                                num_best_views, max_cost, min_uniqueness, min_texture,
                                                depth_margin)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FusionOptions, max_reprojection_px, max_relative_depth,
                                                min_consistent_views, voxel_size_m, outlier_neighbours,
                                                outlier_std_ratio)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DenseOptions, keyframes, sources, stereo, fusion, fusion_neighbours)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RansacOptions, inlier_threshold, min_iterations, max_iterations,
                                                confidence, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TablePlaneOptions, ransac, max_sample_points, max_planes,
                                                min_inlier_share, min_camera_share, min_camera_height)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DepthRefinementOptions, table, table_band_m, object_height_m,
                                                bottom_radius_m, below_table_m, table_margin_m, max_object_height_m,
                                                denoise_radius_m, denoise_min_neighbours, image_scale, max_views,
                                                splat_radius_m, refine, connectivity_relative_depth,
                                                min_region_share, temporal_radius, temporal_relative_depth,
                                                median_radius_px, fill_table)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ViewSurfaceOptions, normal_step_px, max_relative_step, border_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PrimitiveFitOptions, ransac, inlier_threshold_m, extent_quantile,
                                                side_normal_max_cos, lying_max_tilt_deg, upright_max_tilt_deg,
                                                least_squares)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(GeometricSegmenterOptions, min_height_m, max_height_m, surface,
                                                concave_step_px, concave_threshold, max_height_step_m, min_region_share, max_fit_points, fit)
NLOHMANN_JSON_SERIALIZE_ENUM(VotingMethod, {{VotingMethod::kSequential, "sequential"},
                                            {VotingMethod::kMajority, "majority"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MultiViewVotingOptions, method, voxel_size_m, min_overlap,
                                                dbscan_eps_m, dbscan_min_points, nms_overlap, min_views,
                                                min_voxel_votes, min_voxels, min_view_share)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PrimitiveShapesOptions, refinement, segmentation, voting, fit,
                                                min_inlier_ratio, fit_cloud_points, min_points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TexturedModelDetectorOptions, template_views, template_size_px,
                                                template_fill, max_template_features, max_image_features,
                                                sift_contrast_threshold, ratio, distinct_point_m, flann_checks,
                                                ransac_reprojection_px, ransac_iterations, min_inliers,
                                                confidence_inliers, max_instances, seed)
NLOHMANN_JSON_SERIALIZE_ENUM(DopeDecodingOptions::Refinement,
                             {{DopeDecodingOptions::Refinement::kGaussian, "gaussian"},
                              {DopeDecodingOptions::Refinement::kWindowMean, "window_mean"}})
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DopeDecodingOptions, smoothing_sigma, peak_threshold, object_threshold,
                                                corner_threshold, refinement, window, max_affinity_difference,
                                                min_keypoints, output_stride, upsampling_offset)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DopeDetectorOptions, weights, normalization, max_height, device,
                                                decoding)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ObjectDetectionOptions, detector, textured, dope, detections)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(XMeansOptions, max_clusters, max_iterations, min_variance, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PoseFusionOptions, min_keypoints, min_confidence, pnp_sigma_px,
                                                pnp_weight_4, instance_radius, max_instances_per_group, max_overlap,
                                                min_views, min_view_share, rotation_samples, rotation_sigma,
                                                second_translation_samples, second_translation_sigma_m,
                                                second_rotation_samples, second_rotation_sigma, resample_sigma_deg,
                                                xmeans, robust_loss_px, max_lm_iterations, inlier_threshold_px,
                                                symmetry_steps, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ObjectPosesOptions, detection, fusion)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OctoMapOptions, resolution_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(IntegrationOptions, min_known_overlap)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CloudLabelOptions, max_distance_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ViewerOptions, max_points)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ReportOptions, picture_width_px)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PipelineOptions, levels, pose_refiner, pose_refinement, colmap, dense,
                                                shapes, objects, integration, labels, octomap, viewer, report, debug)

bool PipelineOptions::Check(std::string* why) const {
  std::vector<int> sorted = levels;
  std::sort(sorted.begin(), sorted.end());
  const bool ok = std::all_of(levels.begin(), levels.end(), [](int l) { return l >= 1 && l <= 3; }) &&
                  std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  if (!ok) {
    if (why) *why = "levels must be distinct values among 1, 2, 3";
    return false;
  }
  if (pose_refiner != "mvfusion" && pose_refiner != "colmap") {
    if (why) *why = "pose_refiner must be mvfusion or colmap";
    return false;
  }
  // Each part's own check; the first that fails names its field.
  const auto part = [why](const auto& options, const char* name) {
    std::string sub;
    if (options.Check(&sub)) return true;
    if (why) *why = std::string(name) + "." + sub;
    return false;
  };
  return part(pose_refinement, "pose_refinement") && part(colmap, "colmap") && part(dense, "dense") &&
         part(shapes, "shapes") && part(objects, "objects") && part(integration, "integration") &&
         part(octomap, "octomap") && part(labels, "labels") && part(viewer, "viewer") && part(report, "report");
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
  if (dense) text << "; dense: " << dense->BriefReport();
  if (shapes) text << "; shapes: " << shapes->BriefReport();
  if (objects) text << "; objects: " << objects->BriefReport();
  if (!cached_levels.empty()) {
    text << "; unchanged since the last run, loaded: level";
    for (const int level : cached_levels) text << " " << level;
  }
  if (num_primitives_explained > 0) text << "; " << num_primitives_explained << " primitives explained by known objects";
  if (labels) {
    text << "; cloud points: " << labels->Count(PointLabel::kKnownObject) << " on known objects, "
         << labels->Count(PointLabel::kPrimitive) << " on primitives, " << labels->Count(PointLabel::kTable)
         << " on the table, " << labels->Count(PointLabel::kNone) << " unexplained";
  }
  return text.str();
}

namespace {

// What Level 1's stereo needs from either pose refiner.
struct RefinedSparse {
  SparseVisibility visibility;
  std::vector<std::pair<double, double>> depth_ranges;
};

// Level 1 poses from the COLMAP backend (one shared camera needed).
RefinedSparse RefineWithColmap(const Capture& capture, const std::vector<Rigid3d>& kinematic,
                               const ColmapBackendOptions& options, const std::filesystem::path& out,
                               PipelineResult* result) {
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
  RefinedSparse sparse{result->colmap->visibility, {}};
  sparse.depth_ranges = DepthRangesFromSparsePoints(result->colmap->world_from_camera, sparse.visibility);
  return sparse;
}

// Level 1 poses, hand-eye offset, sparse points and depth ranges from our refinement.
RefinedSparse RefineWithOurs(const Capture& capture, const std::vector<cv::Mat>& images,
                             const std::vector<Camera>& cameras, const std::vector<Rigid3d>& kinematic,
                             const PoseRefinementOptions& options, const std::filesystem::path& out,
                             const SharedSift& sift, const ProgressCallback& progress, PipelineResult* result) {
  result->pose_refinement = RefinePoses(images, cameras, kinematic, options, progress, &sift);
  const PoseRefinementResult& refined = *result->pose_refinement;
  if (refined.status != PoseRefinementResult::Status::kSuccess) {
    throw std::runtime_error((capture.folder / "scene.json").string() + ": pose refinement failed: " +
                             refined.status_message);
  }
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    result->model.frames[i].world_from_camera = refined.world_from_camera[i];
  }
  if (!refined.unobserved_frames.empty()) {
    std::string images;
    for (const int f : refined.unobserved_frames) images += (images.empty() ? "" : ", ") + capture.frames[f].image;
    spdlog::warn("run: {} overlap no other image well enough to be matched: their poses stay kinematic, unchecked",
                 images);
  }
  result->model.kinematic_camera_from_camera = refined.kinematic_camera_from_camera;
  if (!refined.sparse_points.points.empty()) {
    WritePointCloudPly(out / "sparse_points.ply", refined.sparse_points);
    result->model.sparse_points = "sparse_points.ply";
  }
  return {refined.visibility, refined.depth_ranges};
}

// Level 1 stereo and fusion: writes point_cloud.ply and depth/NNNNNN.png.
void Densify(const std::vector<cv::Mat>& images, const std::vector<Camera>& cameras, const RefinedSparse& sparse,
             const DenseOptions& options, const std::filesystem::path& out, const ProgressCallback& progress,
             PipelineResult* result) {
  std::vector<Rigid3d> poses;
  for (const SceneFrame& frame : result->model.frames) poses.push_back(frame.world_from_camera);
  result->dense = ReconstructDense(images, cameras, poses, sparse.visibility, sparse.depth_ranges, options, progress);
  const DenseResult& dense = *result->dense;
  if (dense.cloud.points.empty()) {
    throw std::runtime_error("dense reconstruction: no pixel of any depth map was confirmed by other views");
  }
  Timer timer;
  WritePointCloudPly(out / "point_cloud.ply", dense.cloud);
  result->model.point_cloud = "point_cloud.ply";
  std::filesystem::create_directories(out / "depth");
  std::vector<std::string> names(dense.reference_frames.size());
  tbb::parallel_for(std::size_t{0}, dense.reference_frames.size(), [&](std::size_t r) {
    char name[32];
    std::snprintf(name, sizeof(name), "depth/%06d.png", dense.reference_frames[r]);
    WriteImage(out / name, DepthToMillimetres(dense.depth_maps[r]));
    names[r] = name;
  });
  for (std::size_t r = 0; r < names.size(); ++r) result->model.frames[dense.reference_frames[r]].depth_map = names[r];
  result->model.timings_s["write_dense"] = timer.ElapsedSeconds();
}

// The files Level 3 reads besides the capture (detection files, network weights), for its key.
std::string DetectionInputsStamp(const ObjectDetectionOptions& options) {
  std::vector<std::string> stamps;
  if (options.detector == "files" && std::filesystem::is_directory(options.detections)) {
    for (const auto& entry : std::filesystem::directory_iterator(options.detections)) stamps.push_back(FileStamp(entry.path()));
    std::sort(stamps.begin(), stamps.end());
  }
  if (options.detector == "dope") {
    for (const auto& [name, file] : options.dope.weights) stamps.push_back(FileStamp(file));
  }
  return HashKey(stamps);
}

// Each level's stages, and the timing entries of its writing.
const std::vector<std::string> kLevel1Stages = {"pose_refinement", "pose_refinement_colmap", "stereo", "fusion",
                                                "write_dense"};
const std::vector<std::string> kLevel2Stages = {"depth_refinement", "segmentation", "voting", "fitting",
                                                "write_shapes"};
const std::vector<std::string> kLevel3Stages = {"detection", "pose_fusion", "write_objects"};

// Moves the part of an earlier model (cached, stage_cache.h, or an earlier run's in `out`) that
// `level` produced into `model`: Level 1
// the frames' poses, depth ranges and maps, the clouds and the hand-eye offset; Level 2 the table
// and the primitives; Level 3 the known objects; and the level's stages and timings.
void TakeLevel(SceneModel cached, int level, SceneModel* model) {
  if (level == 1) {
    model->frames = std::move(cached.frames);
    model->point_cloud = cached.point_cloud;
    model->sparse_points = cached.sparse_points;
    model->kinematic_camera_from_camera = cached.kinematic_camera_from_camera;
  } else if (level == 2) {
    model->table_plane = cached.table_plane;
    model->primitives = std::move(cached.primitives);
  } else {
    model->objects = std::move(cached.objects);
  }
  const std::vector<std::string>& stages = level == 1 ? kLevel1Stages : level == 2 ? kLevel2Stages : kLevel3Stages;
  for (const std::string& stage : cached.stages) {
    if (std::find(stages.begin(), stages.end(), stage) != stages.end()) model->stages.push_back(stage);
  }
  for (const auto& [stage, seconds] : cached.timings_s) {
    if (std::find(stages.begin(), stages.end(), stage) != stages.end()) model->timings_s[stage] = seconds;
  }
  model->levels.push_back(level);
}

// Whether `out` holds a scene model with Level 1 (of `num_frames` frames; another count throws).
bool HoldsLevel1(const std::filesystem::path& out, std::size_t num_frames) {
  const std::filesystem::path file = out / "scene_model.json";
  if (!std::filesystem::exists(file)) return false;
  const SceneModel previous = ReadSceneModel(file, num_frames);
  return std::find(previous.levels.begin(), previous.levels.end(), 1) != previous.levels.end();
}

// Level 1's outputs from an earlier run in `out`, for later levels run on their own. Level 1's part
// of the model is kept, and Level 2's when `keep_level2` (only Level 3 runs); the rest is recomputed.
PointCloud LoadLevel1(const Capture& capture, const std::filesystem::path& out, bool keep_level2,
                      std::vector<ObservedDepth>* depth_maps, PipelineResult* result) {
  Level1Outputs level1 = ReadLevel1Outputs(out, capture.frames.size());
  *depth_maps = std::move(level1.depth_maps);
  SceneModel& model = level1.model;
  TakeLevel(model, 1, &result->model);
  if (keep_level2 && std::find(model.levels.begin(), model.levels.end(), 2) != model.levels.end()) {
    // Level 3 is redone, and with it which primitives it explains.
    model.primitives.insert(model.primitives.end(), model.explained_primitives.begin(), model.explained_primitives.end());
    TakeLevel(std::move(model), 2, &result->model);
  }
  return std::move(level1.cloud);
}

// primitives.ply: the model's solids as one coloured mesh (removed when there are none).
void WriteSolidsPly(const SceneModel& model, const std::filesystem::path& out) {
  TriangleMesh solids;
  std::vector<Eigen::Vector3f> colours;
  for (const ScenePrimitive& primitive : model.primitives) {
    const TriangleMesh mesh = primitive.shape.ToMesh();
    const int offset = static_cast<int>(solids.vertices.size());
    solids.vertices.insert(solids.vertices.end(), mesh.vertices.begin(), mesh.vertices.end());
    for (const Eigen::Vector3i& t : mesh.triangles) solids.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
    colours.insert(colours.end(), mesh.vertices.size(), PrimitiveColour(primitive.shape.type));
  }
  std::filesystem::remove(out / "primitives.ply");
  if (!solids.triangles.empty()) WriteMeshPly(out / "primitives.ply", solids, colours);
}

// Level 2: primitives into the model, primitives.ply (the solids) and primitives/NNN.ply (regions).
void EstimateShapes(const PointCloud& cloud, const std::vector<Camera>& cameras,
                    const std::vector<ObservedDepth>& depth_maps, const PrimitiveShapesOptions& options,
                    const std::filesystem::path& out, const ProgressCallback& progress, PipelineResult* result) {
  std::vector<Rigid3d> poses;
  for (const SceneFrame& frame : result->model.frames) poses.push_back(frame.world_from_camera);
  result->shapes = EstimatePrimitiveShapes(cloud, cameras, poses, depth_maps, options, progress);
  const PrimitiveShapesResult& shapes = *result->shapes;
  Timer timer;
  if (shapes.refinement.table) result->model.table_plane = shapes.refinement.table->plane;
  std::filesystem::remove_all(out / "primitives");
  for (std::size_t k = 0; k < shapes.primitives.size(); ++k) {
    const FittedPrimitive& fitted = shapes.primitives[k];
    char name[48];
    std::snprintf(name, sizeof(name), "primitives/%03zu.ply", k);
    PointCloud region;
    for (const Eigen::Vector3d& p : fitted.points) region.points.push_back(p.cast<float>());
    WritePointCloudPly(out / name, region);
    result->model.primitives.push_back({fitted.shape, fitted.score, fitted.views, name});
  }
  WriteSolidsPly(result->model, out);
  const std::pair<const char*, double> stages[] = {{"depth_refinement", shapes.refinement_s},
                                                   {"segmentation", shapes.segmentation_s},
                                                   {"voting", shapes.voting_s},
                                                   {"fitting", shapes.fitting_s}};
  for (const auto& [stage, seconds] : stages) {
    result->model.stages.push_back(stage);
    result->model.timings_s[stage] = seconds;
  }
  result->model.timings_s["write_shapes"] = timer.ElapsedSeconds();
  result->model.levels.push_back(2);
}

// --debug: Level 2's virtual depth maps and instance labels.
void WriteShapesDebug(const PrimitiveShapesResult& shapes, const std::filesystem::path& out) {
  const std::filesystem::path folder = out / "debug";
  std::filesystem::create_directories(folder);
  tbb::parallel_for(std::size_t{0}, shapes.refinement.views.size(), [&](std::size_t k) {
    const VirtualView& view = shapes.refinement.views[k];
    char raw[64], refined[64], labels[64];
    std::snprintf(raw, sizeof(raw), "virtual_depth_raw_%06d.png", view.frame);
    std::snprintf(refined, sizeof(refined), "virtual_depth_refined_%06d.png", view.frame);
    std::snprintf(labels, sizeof(labels), "instances_%06d.png", view.frame);
    WriteImage(folder / raw, DepthToMillimetres(view.raw_depth));
    WriteImage(folder / refined, DepthToMillimetres(view.depth));
    cv::Mat label(view.depth.size(), CV_8U, cv::Scalar(0));
    if (k < shapes.instances.size()) {
      for (std::size_t i = 0; i < shapes.instances[k].size() && i < 255; ++i) {
        label.setTo(static_cast<int>(i + 1), shapes.instances[k][i].mask);
      }
    }
    WriteImage(folder / labels, label);
  });
}

// Level 3: known-object poses into the model; with `debug`, the detections as detection files.
void EstimateObjects(const Capture& capture, const std::vector<ObjectModel>& models, const std::vector<cv::Mat>& images,
                     const SharedSift& sift, const ObjectPosesOptions& options, bool debug,
                     const std::filesystem::path& out, const ProgressCallback& progress, PipelineResult* result) {
  std::vector<Rigid3d> poses;
  for (const SceneFrame& frame : result->model.frames) poses.push_back(frame.world_from_camera);
  result->objects = EstimateObjectPoses(capture, models, images, poses, options, progress, &sift);
  const ObjectPosesResult& objects = *result->objects;
  Timer timer;
  for (const FusedObject& object : objects.fusion.objects) {
    result->model.objects.push_back({object.name, object.world_from_object, object.score, object.views});
  }
  if (debug) {
    std::filesystem::create_directories(out / "debug/detections");
    tbb::parallel_for(std::size_t{0}, capture.frames.size(), [&](std::size_t f) {
      WriteDetectionFile(DetectionFilePath(out / "debug/detections", capture.frames[f].image), capture.frames[f].image,
                         objects.detections[f]);
    });
  }
  result->model.stages.push_back("detection");
  result->model.stages.push_back("pose_fusion");
  result->model.timings_s["detection"] = objects.setup_s + objects.detection_s;
  result->model.timings_s["pose_fusion"] = objects.fusion_s;
  if (debug) result->model.timings_s["write_objects"] = timer.ElapsedSeconds();
  result->model.levels.push_back(3);
}

}  // namespace

std::string CaptureName(const std::filesystem::path& capture_folder) {
  return std::filesystem::absolute(capture_folder / "scene.json").parent_path().filename().string();
}

Level1Outputs ReadLevel1Outputs(const std::filesystem::path& out, std::size_t num_frames,
                                const std::filesystem::path& model_file) {
  const std::filesystem::path file = model_file.empty() ? out / "scene_model.json" : model_file;
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error(file.string() + ": not found; levels 2 and 3 without level 1 need level 1's outputs in " +
                             out.string() + " (run with --levels 1 first)");
  }
  Level1Outputs level1;
  level1.model = ReadSceneModel(file, num_frames);
  const SceneModel& model = level1.model;
  if (std::find(model.levels.begin(), model.levels.end(), 1) == model.levels.end() || model.point_cloud.empty()) {
    throw std::runtime_error(file.string() + ": levels: has no level 1 result (run with --levels 1 first)");
  }
  level1.cloud = ReadPointCloudPly(out / model.point_cloud);
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    if (model.frames[i].depth_map.empty()) continue;
    level1.depth_maps.push_back({static_cast<int>(i), MillimetresToDepth(ReadDepthImage(out / model.frames[i].depth_map))});
  }
  return level1;
}

PipelineResult RunPipeline(const std::filesystem::path& capture_folder, const std::filesystem::path& out,
                           const PipelineOptions& options, const ProgressCallback& progress) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  PipelineResult result;
  Timer timer;
  auto requested = [&](int level) {
    return std::find(options.levels.begin(), options.levels.end(), level) != options.levels.end();
  };
  const bool level1 = requested(1);
  // Levels 1 and 3 decode every image anyway, with the same checks: read them once.
  const bool decode = level1 || requested(3);
  const Capture capture = ReadCapture(capture_folder, {.check_images = !decode});
  if (capture.frames.size() < 2) {
    throw std::runtime_error((capture.folder / "scene.json").string() +
                             ": frames: a reconstruction needs at least 2 frames, got " +
                             std::to_string(capture.frames.size()));
  }
  // Every known-object mesh must load; Level 3, the integration and the planner exports use them.
  const std::vector<ObjectModel> known_models = LoadObjectModels(capture);
  std::vector<cv::Mat> images;
  if (decode) images = ReadCaptureImages(capture);
  result.num_frames = capture.frames.size();
  result.num_known_objects = capture.objects.size();
  result.model.timings_s["validate"] = timer.ElapsedSeconds();
  if (progress) progress("validate", 1, 1);

  for (const CaptureFrame& frame : capture.frames) {
    result.model.frames.push_back({frame.image, frame.world_from_camera, std::nullopt, ""});
  }
  PointCloud loaded_cloud;
  std::vector<ObservedDepth> depth_maps;
  // Later levels on their own build on Level 1 in `out`: Level 2 needs it; Level 3 alone uses its
  // poses when it is there and the kinematic ones otherwise. A run with Level 1 never reads `out`.
  const bool level3_alone = !level1 && !requested(2) && requested(3);
  if (!level1 && (requested(2) || (level3_alone && HoldsLevel1(out, capture.frames.size())))) {
    loaded_cloud = LoadLevel1(capture, out, !requested(2), &depth_maps, &result);
  } else if (level3_alone) {
    spdlog::info("run: no level 1 in {}: level 3 uses the kinematic poses", out.string());
  }
  // Levels run with Level 1 are resumable (stage_cache.h): each level's key covers the capture's
  // files, the options it reads and the key of Level 1; a level whose key matches is loaded from
  // `out`/cache/ instead of computed. Levels run without Level 1 build on `out` as it is.
  StageCache cache(out);
  const std::string level1_key =
      HashKey({CaptureFingerprint(capture),
               nlohmann::json({options.pose_refiner, options.pose_refinement, options.colmap, options.dense}).dump()});
  const std::string level2_key = HashKey({level1_key, nlohmann::json(options.shapes).dump(), std::to_string(options.debug)});
  const std::string level3_key = HashKey({level1_key, nlohmann::json(options.objects).dump(),
                                          DetectionInputsStamp(options.objects.detection), std::to_string(options.debug)});
  // Loads `level` from the cache when its key matches; false when it must be computed (then the
  // cache forgets it until it is done again).
  const auto cached = [&](int level, const std::string& key) {
    const std::string stage = "level" + std::to_string(level);
    if (level1 && cache.Holds(stage, key)) {
      try {
        if (level == 1) {
          Level1Outputs outputs = ReadLevel1Outputs(out, capture.frames.size(), cache.File(stage));
          loaded_cloud = std::move(outputs.cloud);
          depth_maps = std::move(outputs.depth_maps);
          TakeLevel(std::move(outputs.model), 1, &result.model);
        } else {
          TakeLevel(ReadSceneModel(cache.File(stage), capture.frames.size()), level, &result.model);
        }
        result.cached_levels.push_back(level);
        spdlog::info("run: level {} is unchanged since the last run in {}: loaded", level, out.string());
        return true;
      } catch (const std::runtime_error& error) {
        spdlog::warn("run: level {}'s cache is unusable ({}): computing it", level, error.what());
      }
    }
    cache.Forget(stage);
    return false;
  };
  const auto remember = [&](int level, const std::string& key) {
    if (!level1) return;
    const std::string stage = "level" + std::to_string(level);
    std::filesystem::create_directories(cache.File(stage).parent_path());
    WriteSceneModel(result.model, cache.File(stage));
    cache.Record(stage, key);
  };
  // Level 1's matching and Level 3's textured detector each want SIFT features of every image:
  // one pass per image serves both (geometry/sift.h), made when the first of them asks.
  std::optional<SiftRequest> sift_request;
  if (level1 && options.pose_refiner != "colmap") sift_request = options.pose_refinement.features.Sift();
  if (const std::optional<SiftRequest> detector = ImageSiftRequest(options.objects.detection); detector && requested(3)) {
    sift_request = sift_request ? sift_request->Covering(*detector) : *detector;
  }
  const SharedSift sift(images, sift_request.value_or(SiftRequest()));
  if (level1 && !cached(1, level1_key)) {
    std::filesystem::create_directories(out);
    timer.Restart();
    const std::vector<Rigid3d> kinematic = capture.WorldFromCameras();
    const std::vector<Camera> cameras = capture.Cameras();
    const std::string stage = options.pose_refiner == "colmap" ? "pose_refinement_colmap" : "pose_refinement";
    const RefinedSparse sparse =
        options.pose_refiner == "colmap"
            ? RefineWithColmap(capture, kinematic, options.colmap, out, &result)
            : RefineWithOurs(capture, images, cameras, kinematic, options.pose_refinement, out, sift, progress, &result);
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      if (sparse.depth_ranges[i].second > 0) result.model.frames[i].depth_range = sparse.depth_ranges[i];
    }
    result.model.stages.push_back(stage);
    result.model.timings_s[stage] = timer.ElapsedSeconds();
    Densify(images, cameras, sparse, options.dense, out, progress, &result);
    result.model.stages.push_back("stereo");
    result.model.stages.push_back("fusion");
    result.model.timings_s["stereo"] = result.dense->stereo_s;
    result.model.timings_s["fusion"] = result.dense->fusion_s;
    result.model.levels.push_back(1);
    for (std::size_t r = 0; r < result.dense->reference_frames.size(); ++r) {
      depth_maps.push_back({result.dense->reference_frames[r], result.dense->depth_maps[r]});
    }
    remember(1, level1_key);
  }
  // Level 1's cloud: just computed, or read from `out`.
  const PointCloud& cloud = result.dense ? result.dense->cloud : loaded_cloud;
  if (requested(2) && !cached(2, level2_key)) {
    EstimateShapes(cloud, capture.Cameras(), depth_maps, options.shapes, out, progress, &result);
    if (options.debug) WriteShapesDebug(*result.shapes, out);
    remember(2, level2_key);
  }
  if (requested(3) && !cached(3, level3_key)) {
    std::filesystem::create_directories(out);
    EstimateObjects(capture, known_models, images, sift, options.objects, options.debug, out, progress, &result);
    remember(3, level3_key);
  }
  // Known objects win over primitives: Level 2 also fitted solids to the known objects.
  const std::vector<bool> explained = ExplainedByKnownObjects(result.model, known_models, options.integration);
  if (std::find(explained.begin(), explained.end(), true) != explained.end()) {
    std::vector<ScenePrimitive> kept;
    for (std::size_t p = 0; p < explained.size(); ++p) {
      (explained[p] ? result.model.explained_primitives : kept).push_back(result.model.primitives[p]);
    }
    result.num_primitives_explained = static_cast<int>(result.model.primitives.size() - kept.size());
    result.model.primitives = std::move(kept);
    spdlog::info("run: {} primitives are known objects and were dropped", result.num_primitives_explained);
  }
  if (requested(2)) WriteSolidsPly(result.model, out);
  std::sort(result.model.levels.begin(), result.model.levels.end());

  timer.Restart();
  std::vector<CaptureFrame> refined_frames = capture.frames;
  for (std::size_t i = 0; i < refined_frames.size(); ++i) {
    refined_frames[i].world_from_camera = result.model.frames[i].world_from_camera;
  }
  WriteColmapText(ColmapModelFromFrames(refined_frames), out / "colmap");
  // What planners load: the solids and known objects as a MoveIt scene, the occupied space as an
  // OctoMap (the dense cloud where Level 1 is in the model).
  const std::string scene_name = CaptureName(capture.folder);
  WriteMoveItScene(out / "planning_scene.scene", scene_name, result.model, known_models);
  WriteOctoMap(out / "occupancy.bt", cloud, result.model, known_models, options.octomap);
  WriteJsonAtomically(out / "options.json", PipelineOptionsToJson(options));
  std::filesystem::remove(out / "labelled_cloud.ply");
  result.model.labelled_cloud.clear();
  const bool later_levels = std::any_of(result.model.levels.begin(), result.model.levels.end(), [](int l) { return l > 1; });
  if (!cloud.points.empty() && later_levels) {
    result.labels = LabelCloud(cloud, result.model, known_models, options.labels);
    WriteLabelledCloudPly(out / "labelled_cloud.ply", cloud, *result.labels);
    result.model.labelled_cloud = "labelled_cloud.ply";
  }
  WriteViewerPage(out / "index.html",
                  SceneViewerContent(scene_name, result.model, cloud, known_models, result.labels ? &*result.labels : nullptr),
                  options.viewer);
  WriteReportPage(out / "report.html", scene_name, result.model, cloud, known_models, nullptr, options.report);
  result.model.timings_s["write"] = timer.ElapsedSeconds();
  WriteSceneModel(result.model, out / "scene_model.json");
  return result;
}

}  // namespace mvf
