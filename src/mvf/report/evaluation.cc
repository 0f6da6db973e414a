#include "mvf/report/evaluation.h"

#include <algorithm>
#include <utility>

#include <nlohmann/json.hpp>

#include "mvf/eval/depth_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/integration/integration.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
#include "mvf/objects/object_model.h"
#include "mvf/report/pages.h"
#include "mvf/util/random.h"
#include "mvf/util/text_table.h"

namespace mvf {

namespace {

// The paper's detection rate (eval/detection_rate.h) of a scene model against the capture's
// ground truth: the primitives alone (kept and explained), the known objects alone (their cuboids
// at the fused poses; `models` by name) and the integrated scene.
DetectionRates EvaluateSceneDetection(const Capture& capture, const GroundTruth& truth, const SceneModel& model,
                                      const std::vector<ObjectModel>& models) {
  std::vector<Primitive> true_unknown, kept, known_solids;
  for (const GroundTruthPrimitive& p : truth.primitives) true_unknown.push_back(p.shape);
  for (const ScenePrimitive& p : model.primitives) kept.push_back(p.shape);
  std::vector<Primitive> all_primitives = kept;
  for (const ScenePrimitive& p : model.explained_primitives) all_primitives.push_back(p.shape);
  for (const std::optional<Primitive>& cuboid : KnownObjectCuboids(model, models)) {
    if (cuboid) known_solids.push_back(*cuboid);
  }
  return EvaluateDetectionRates(true_unknown, KnownObjectSolids(capture, truth), all_primitives, kept, known_solids);
}

// Level 2: the model's primitives (and their segmented points) against the true ones.
PrimitiveEvaluation EvaluateModelPrimitives(const Capture& capture, const GroundTruth& truth, const SceneModel& model,
                                            const std::filesystem::path& out) {
  PrimitiveEvaluation evaluation;
  std::vector<Primitive> true_shapes, predicted;
  for (const GroundTruthPrimitive& p : truth.primitives) true_shapes.push_back(p.shape);
  std::vector<std::vector<Eigen::Vector3d>> regions;
  for (const ScenePrimitive& p : model.primitives) {
    predicted.push_back(p.shape);
    std::vector<Eigen::Vector3d> points;
    if (!p.points.empty()) {
      for (const Eigen::Vector3f& q : ReadPointCloudPly(out / p.points).points) points.push_back(q.cast<double>());
    }
    regions.push_back(std::move(points));
  }
  evaluation.metrics =
      EvaluatePrimitives(true_shapes, predicted, regions, KnownObjectSolids(capture, truth), model.table_plane);
  for (const Primitive& p : true_shapes) evaluation.true_types.push_back(p.type);
  for (const Primitive& p : predicted) evaluation.predicted_types.push_back(p.type);
  return evaluation;
}

// Level 3: the model's known-object poses against the true ones.
ObjectEvaluation EvaluateModelObjects(const std::vector<ObjectModel>& models, const GroundTruth& truth,
                                      const SceneModel& model) {
  Rng rng(1);
  const std::vector<PoseEvalModel> eval_models = MakePoseEvalModels(models, 0.005, rng);
  std::vector<PoseInstance> true_poses, predicted;
  ObjectEvaluation evaluation;
  for (const GroundTruthObject& o : truth.objects) {
    true_poses.push_back({o.name, o.world_from_object});
    evaluation.true_names.push_back(o.name);
  }
  for (const SceneObject& o : model.objects) predicted.push_back({o.name, o.world_from_object});
  evaluation.metrics = EvaluatePoses(true_poses, predicted, eval_models);
  evaluation.predicted = model.objects;
  return evaluation;
}

// An accuracy-threshold curve for eval.json and report.html: every 5th of its thresholds (60 of
// 300), millimetres.
nlohmann::json CurveToJson(const AccuracyCurve& curve) {
  nlohmann::json json = {{"threshold_mm", nlohmann::json::array()}, {"accuracy", nlohmann::json::array()}};
  for (std::size_t k = 4; k < curve.thresholds.size(); k += 5) {
    json["threshold_mm"].push_back(1000 * curve.thresholds[k]);
    json["accuracy"].push_back(curve.accuracy[k]);
  }
  return json;
}

nlohmann::json StatsToJson(const ErrorStats& stats, double scale) {
  return {{"mean", stats.mean * scale}, {"median", stats.median * scale}, {"max", stats.max * scale}};
}

std::string PrimitiveTables(const PrimitiveEvaluation& evaluation) {
  const PrimitiveMetrics& m = evaluation.metrics;
  TextTable summary({"primitives vs truth", "true", "predicted", "detected", "rate", "false pos", "type acc",
                     "ADD-S AUC", "ADD-S < 2 cm", "seg AUC", "centre mm", "size mm"});
  summary.AddRow({"fitted solids", std::to_string(m.num_truth), std::to_string(m.num_predictions),
                  std::to_string(m.num_detected), FormatFixed(m.detection_rate, 3), std::to_string(m.num_false_positives),
                  FormatFixed(m.type_accuracy, 3), FormatFixed(m.add_s.auc, 3), FormatFixed(m.add_s_accuracy_2cm, 3),
                  FormatFixed(m.segmentation.auc, 3), FormatFixed(1000 * m.median_centre_error_m, 1),
                  FormatFixed(1000 * m.median_size_error_m, 1)});
  TextTable objects({"true primitive", "type", "matched", "coverage", "volume ratio", "detected", "centre mm",
                     "size mm", "ADD-S mm"});
  for (std::size_t t = 0; t < m.matches.size(); ++t) {
    const PrimitiveMatch& match = m.matches[t];
    const std::string matched =
        match.prediction < 0 ? "-" : std::string(PrimitiveTypeName(evaluation.predicted_types[match.prediction]));
    objects.AddRow({std::to_string(t), std::string(PrimitiveTypeName(evaluation.true_types[t])), matched,
                    FormatFixed(match.coverage, 2), FormatFixed(match.volume_ratio, 2), match.detected ? "yes" : "no",
                    FormatFixed(1000 * match.centre_error_m, 1), FormatFixed(1000 * match.size_error_m, 1),
                    FormatFixed(1000 * match.add_s_m, 1)});
  }
  return "\n" + summary.ToString() + "\n" + objects.ToString();
}

std::string ObjectTables(const ObjectEvaluation& evaluation) {
  const PoseMetrics& m = evaluation.metrics;
  TextTable summary({"known objects vs truth", "true", "predicted", "false pos", "ADD AUC", "ADD < 2 cm",
                     "median rot deg", "median trans mm"});
  summary.AddRow({"ADD (ADD-S if symmetric)", std::to_string(m.num_truth), std::to_string(m.num_predicted),
                  std::to_string(m.num_false_positives), FormatFixed(m.auc, 3), FormatFixed(m.accuracy_2cm, 3),
                  FormatFixed(m.median_rotation_deg, 2), FormatFixed(1000 * m.median_translation_m, 1)});
  TextTable objects({"true object", "found", "ADD mm", "rot deg", "trans mm", "views", "score", "detector"});
  for (const PoseMatch& match : m.matches) {
    const bool found = match.predicted >= 0;
    const SceneObject* o = found ? &evaluation.predicted[match.predicted] : nullptr;
    objects.AddRow({evaluation.true_names[match.truth], found ? "yes" : "no",
                    found ? FormatFixed(1000 * match.add_m, 1) : "-", found ? FormatFixed(match.rotation_deg, 2) : "-",
                    found ? FormatFixed(1000 * match.translation_m, 1) : "-", found ? std::to_string(o->views) : "-",
                    found ? FormatFixed(o->score, 2) : "-", found ? o->detector : "-"});
  }
  return "\n" + summary.ToString() + "\n" + objects.ToString();
}

}  // namespace

EvaluationInputs ReadEvaluationInputs(const std::filesystem::path& capture_folder, const std::filesystem::path& out) {
  EvaluationInputs inputs;
  inputs.out = out;
  inputs.capture = ReadCapture(capture_folder, {.check_images = false});
  const std::size_t n = inputs.capture.frames.size();
  inputs.truth = ReadGroundTruth(inputs.capture.folder / "groundtruth.json", n);
  inputs.model = ReadSceneModel(out / "scene_model.json", n);
  if (!inputs.model.point_cloud.empty()) inputs.cloud = ReadPointCloudPly(out / inputs.model.point_cloud);
  inputs.known_models = LoadObjectModels(inputs.capture);
  return inputs;
}

SceneEvaluation EvaluateScene(const EvaluationInputs& inputs) {
  const Capture& capture = inputs.capture;
  const GroundTruth& truth = inputs.truth;
  const SceneModel& model = inputs.model;
  const std::filesystem::path& out = inputs.out;
  const std::vector<Rigid3d> kinematic = capture.WorldFromCameras();
  std::vector<Rigid3d> estimated;
  for (const SceneFrame& frame : model.frames) estimated.push_back(frame.world_from_camera);

  SceneEvaluation evaluation;
  evaluation.num_frames = capture.frames.size();
  const auto add = [&](const std::string& label, const std::string& key, const std::vector<double>& rotation,
                       const std::vector<double>& translation) {
    evaluation.cameras.push_back({key, label, ComputeErrorStats(rotation), ComputeErrorStats(translation)});
  };
  const CameraErrors input = EvaluateCameraPoses(kinematic, truth.world_from_camera);
  const CameraErrors output = EvaluateCameraPoses(estimated, truth.world_from_camera);
  add("kinematic input (absolute)", "kinematic_absolute", input.rotation_deg, input.translation_m);
  add("scene model (absolute)", "model_absolute", output.rotation_deg, output.translation_m);
  add("scene model (Sim3-aligned)", "model_aligned", output.aligned_rotation_deg, output.aligned_translation_m);
  // The information limits: the true relative geometry placed by the kinematic priors alone.
  for (const bool hand_eye : {true, false}) {
    InformationLimitOptions limit_options;
    limit_options.estimate_hand_eye = hand_eye;
    const CameraErrors limit =
        EvaluateCameraPoses(InformationLimitPoses(truth.world_from_camera, kinematic, limit_options), truth.world_from_camera);
    add(hand_eye ? "information limit (absolute)" : "limit without hand-eye unknown",
        hand_eye ? "limit_absolute" : "limit_without_hand_eye", limit.rotation_deg, limit.translation_m);
  }

  // Depth maps against the rendered true depth (synthetic captures have truth/depth/).
  DepthMapErrors depth_errors;
  int depth_maps = 0;
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    const std::filesystem::path true_depth = TrueDepthPath(capture.folder, i);
    if (model.frames[i].depth_map.empty() || !std::filesystem::exists(true_depth)) continue;
    CompareDepthMaps(ReadDepthImage(out / model.frames[i].depth_map), ReadDepthImage(true_depth), &depth_errors);
    ++depth_maps;
  }
  if (depth_maps > 0) {
    const std::vector<double>& errors = depth_errors.errors_m;
    const double within = static_cast<double>(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.005; })) /
                          std::max<std::size_t>(1, errors.size());
    evaluation.depth_maps = DepthMapEvaluation{depth_maps, ComputeErrorStats(errors), within, depth_errors.Completeness()};
  }

  // Clouds against the true surface: absolute, and moved by the cameras' similarity alignment
  // (which measures the reconstruction rather than the world-frame limit).
  if (!truth.surface.empty() && (!model.point_cloud.empty() || !model.sparse_points.empty())) {
    const PointCloud surface = ReadPointCloudPly(capture.folder / truth.surface);
    const Eigen::AlignedBox3d crop = BoundsWithMargin(surface, 0.05);
    const std::vector<double> thresholds = {0.002, 0.005, 0.01, 0.025};
    for (const auto& [label, file] : {std::pair<std::string, std::string>{"dense cloud", model.point_cloud},
                                      {"sparse points", model.sparse_points}}) {
      if (file.empty()) continue;
      PointCloud cloud = label == "dense cloud" ? inputs.cloud : ReadPointCloudPly(out / file);
      for (const bool aligned : {false, true}) {
        if (aligned) {
          if (!output.alignment) continue;
          for (Eigen::Vector3f& p : cloud.points) p = (*output.alignment * p.cast<double>()).cast<float>();
        }
        evaluation.clouds.push_back({label + (aligned ? " (Sim3-aligned)" : " (absolute)"),
                                     ComputeFScores(cloud, surface, thresholds, crop)});
      }
    }
  }
  const std::vector<ObjectModel>& models = inputs.known_models;
  if (model.HasLevel(2)) evaluation.primitives = EvaluateModelPrimitives(capture, truth, model, out);
  if (model.HasLevel(3) && !truth.objects.empty()) evaluation.objects = EvaluateModelObjects(models, truth, model);
  if (model.HasLevel(2) || model.HasLevel(3)) {
    evaluation.detection_rates = EvaluateSceneDetection(capture, truth, model, models);
  }
  return evaluation;
}

std::string EvaluationTables(const SceneEvaluation& evaluation) {
  TextTable cameras({"camera poses (" + std::to_string(evaluation.num_frames) + " frames)", "rot mean deg",
                     "rot median", "rot max", "pos mean mm", "pos median", "pos max"});
  for (const CameraPoseErrors& c : evaluation.cameras) {
    const ErrorStats &r = c.rotation_deg, &t = c.translation_m;
    cameras.AddRow({c.label, FormatFixed(r.mean, 3), FormatFixed(r.median, 3), FormatFixed(r.max, 3),
                    FormatFixed(1000 * t.mean, 2), FormatFixed(1000 * t.median, 2), FormatFixed(1000 * t.max, 2)});
  }
  std::string text = cameras.ToString();
  if (const std::optional<DepthMapEvaluation>& d = evaluation.depth_maps) {
    TextTable depth({"depth maps vs true depth", "maps", "median mm", "mean mm", "p90 mm", "<= 5 mm", "completeness"});
    depth.AddRow({"fused depth maps", std::to_string(d->maps), FormatFixed(1000 * d->errors_m.median, 2),
                  FormatFixed(1000 * d->errors_m.mean, 2), FormatFixed(1000 * d->errors_m.p90, 2),
                  FormatFixed(d->within_5mm, 3), FormatFixed(d->completeness, 3)});
    text += "\n" + depth.ToString();
  }
  if (!evaluation.clouds.empty()) {
    TextTable clouds({"cloud vs true surface", "tau mm", "precision", "recall", "F-score", "points"});
    for (const CloudEvaluation& cloud : evaluation.clouds) {
      for (const FScore& f : cloud.scores) {
        clouds.AddRow({cloud.name, FormatFixed(1000 * f.threshold_m, 0), FormatFixed(f.precision, 3),
                       FormatFixed(f.recall, 3), FormatFixed(f.fscore, 3), std::to_string(f.reconstructed_points)});
      }
    }
    text += "\n" + clouds.ToString();
  }
  if (evaluation.primitives) text += PrimitiveTables(*evaluation.primitives);
  if (evaluation.objects) text += ObjectTables(*evaluation.objects);
  if (const std::optional<DetectionRates>& r = evaluation.detection_rates) {
    TextTable table({"detection rate (" + std::to_string(r->num_unknown) + " unknown + " + std::to_string(r->num_known) +
                         " known objects)",
                     "detected", "rate"});
    table.AddRow({"Level 2 primitives alone", std::to_string(r->primitives_detected), FormatFixed(r->primitives_rate, 3)});
    table.AddRow({"Level 3 known objects alone", std::to_string(r->known_detected), FormatFixed(r->known_rate, 3)});
    table.AddRow({"integrated scene", std::to_string(r->integrated_detected), FormatFixed(r->integrated_rate, 3)});
    text += "\n" + table.ToString();
  }
  return text;
}

nlohmann::json EvaluationToJson(const SceneEvaluation& evaluation) {
  nlohmann::json json = {{"frames", evaluation.num_frames}};
  for (const CameraPoseErrors& c : evaluation.cameras) {
    json["cameras"][c.key] = {{"rotation_deg", StatsToJson(c.rotation_deg, 1)},
                              {"position_mm", StatsToJson(c.translation_m, 1000)}};
  }
  if (const std::optional<DepthMapEvaluation>& d = evaluation.depth_maps) {
    json["depth_maps"] = {{"maps", d->maps},          {"median_mm", 1000 * d->errors_m.median},
                          {"mean_mm", 1000 * d->errors_m.mean}, {"p90_mm", 1000 * d->errors_m.p90},
                          {"within_5mm", d->within_5mm}, {"completeness", d->completeness}};
  }
  for (const CloudEvaluation& cloud : evaluation.clouds) {
    for (const FScore& f : cloud.scores) {
      json["clouds"][cloud.name].push_back({{"threshold_mm", 1000 * f.threshold_m}, {"precision", f.precision},
                                            {"recall", f.recall}, {"fscore", f.fscore}});
    }
  }
  if (evaluation.primitives) {
    const PrimitiveMetrics& m = evaluation.primitives->metrics;
    nlohmann::json per_object = nlohmann::json::array();
    for (const PrimitiveMatch& match : m.matches) {
      per_object.push_back({{"prediction", match.prediction}, {"coverage", match.coverage},
                            {"volume_ratio", match.volume_ratio}, {"detected", match.detected},
                            {"type_correct", match.type_correct},
                            {"centre_error_mm", match.prediction < 0 ? -1.0 : 1000 * match.centre_error_m},
                            {"add_s_mm", match.prediction < 0 ? -1.0 : 1000 * match.add_s_m}});
    }
    json["primitives"] = {{"true", m.num_truth}, {"predicted", m.num_predictions}, {"detected", m.num_detected},
                          {"detection_rate", m.detection_rate}, {"false_positives", m.num_false_positives},
                          {"type_accuracy", m.type_accuracy}, {"add_s_auc", m.add_s.auc},
                          {"add_s_accuracy_2cm", m.add_s_accuracy_2cm}, {"add_s_curve", CurveToJson(m.add_s)},
                          {"segmentation_auc", m.segmentation.auc}, {"objects", per_object}};
  }
  if (evaluation.objects) {
    const PoseMetrics& m = evaluation.objects->metrics;
    nlohmann::json per_object = nlohmann::json::array();
    for (const PoseMatch& match : m.matches) {
      const bool found = match.predicted >= 0;
      per_object.push_back({{"name", evaluation.objects->true_names[match.truth]},
                            {"prediction", match.predicted},
                            {"add_mm", found ? 1000 * match.add_m : -1.0},
                            {"rotation_deg", found ? match.rotation_deg : -1.0},
                            {"translation_mm", found ? 1000 * match.translation_m : -1.0}});
    }
    json["objects"] = {{"true", m.num_truth},         {"predicted", m.num_predicted},
                       {"false_positives", m.num_false_positives}, {"add_auc", m.auc}, {"add_curve", CurveToJson(m.curve)},
                       {"add_accuracy_2cm", m.accuracy_2cm},      {"median_rotation_deg", m.median_rotation_deg},
                       {"median_translation_mm", 1000 * m.median_translation_m}, {"objects", per_object}};
  }
  if (const std::optional<DetectionRates>& r = evaluation.detection_rates) {
    json["detection_rates"] = {{"objects", r->num_objects},        {"unknown", r->num_unknown},
                               {"known", r->num_known},            {"primitives_detected", r->primitives_detected},
                               {"known_detected", r->known_detected}, {"integrated_detected", r->integrated_detected},
                               {"primitives_rate", r->primitives_rate}, {"known_rate", r->known_rate},
                               {"integrated_rate", r->integrated_rate}};
  }
  return json;
}

void WriteEvaluation(const EvaluationInputs& inputs, const SceneEvaluation& evaluation) {
  const std::filesystem::path& out = inputs.out;
  const Capture& capture = inputs.capture;
  const SceneModel& model = inputs.model;
  const std::vector<ObjectModel>& models = inputs.known_models;
  WriteJsonAtomically(out / "eval.json", EvaluationToJson(evaluation));
  // The pages, now with the evaluation and the true solids (the options `run` wrote, if any).
  const PointCloud& cloud = inputs.cloud;
  // The options of the labels and the pages that the run wrote, when it wrote them (no other key
  // of options.json is read).
  CloudLabelOptions labels_options;
  PageOptions pages;
  if (const std::filesystem::path file = out / "options.json"; std::filesystem::exists(file)) {
    const nlohmann::json written = ReadJsonFile(file);
    if (written.contains("labels")) {
      labels_options = OptionsFromJson<CloudLabelOptions>(written.at("labels"), CloudLabelOptions(), file.string() + ": labels");
    }
    if (written.contains("pages")) {
      pages = OptionsFromJson<PageOptions>(written.at("pages"), PageOptions(), file.string() + ": pages");
    }
  }
  const CloudLabels labels = LabelCloud(cloud, model, models, labels_options);
  PageEvaluation page_evaluation{evaluation, KnownObjectSolids(capture, inputs.truth)};
  for (const GroundTruthPrimitive& p : inputs.truth.primitives) page_evaluation.true_solids.push_back(p.shape);
  WritePages(out, CaptureName(capture.folder), model, cloud, models, &labels, pages, &page_evaluation);
}

}  // namespace mvf
