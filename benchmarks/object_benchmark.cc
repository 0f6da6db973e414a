// Level 3 suite: generated 60-frame 640x480 tabletops with known objects (procedural boxes and
// cans, with --bottles plain-coloured bottles, plus the scanned HOPE ketchup bottle when
// ../shared/data/hope_ketchup is there) among unknown ones. Per detection source, the single-view baseline (every detection's PnP pose scored
// on its own in its camera, against the objects visible there, as DOPE is scored) and the
// multi-view fusion (MV-DOPE) on the kinematic poses and on Level 1's refined poses (`mvfusion
// run --levels 1`, cached) side by side: ADD(-S) AUC over 0-10 cm,
// accuracy at 2 cm, median rotation and translation errors, false positives, and time. Sources:
// the textured-model detector, simulated detections at three noise levels, the shape detector
// on Level 1's cloud and depth maps, and the two detectors combined as `run` combines them.
// Writes JSON.
// --hard: objects against each other (touching clutter, so partly hidden in most views), two
// plain-coloured boxes (scored by ADD-S: a plain box looks the same under its 180 deg turns),
// the first grocery box twice side by side, and a listed model that is not on the table: the
// first plain box 10-15% longer.
//   build/benchmarks/object_benchmark [--seeds 3] [--frames 60] [--bottles 0] [--hard] [--cache DIR]
//     [--json out.json] [--hope PATH_TO_textured.obj]

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "mvf/eval/pose_metrics.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/objects/cuboid_pnp.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/object_poses.h"
#include "mvf/objects/pose_fusion.h"
#include "mvf/objects/textured_model_detector.h"
#include "mvf/scene/pipeline.h"
#include "mvf/synth/detection_simulator.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

struct Source {
  std::string name;
  bool textured = false;
  mvf::DetectionNoiseOptions noise;
  // The shape detector (objects/shape_detector.h) on Level 1's cloud and depth maps, alone or
  // combined with the textured detector's fused objects: multi-view on Level 1 only.
  bool shape = false, combined = false;
  bool PerView() const { return !shape && !combined; }
};

struct Tally {
  std::vector<mvf::PoseMetrics> parts;
  double seconds = 0;  // per scene (multi-view) or per view (single view), summed over scenes
  int scenes = 0;
  std::map<std::string, std::vector<double>> errors_by_kind;  // multi-view on Level 1 poses
};

// What kind of known object a generated name is: textured boxes, labelled cans, banded
// (texture-poor, symmetric) cans, plain bottles and boxes, or the user's mesh; `pair` when the
// scene holds two instances of it side by side.
std::string Kind(const std::string& name, bool symmetric, bool pair) {
  std::string kind = name + " (scanned mesh)";
  if (name.rfind("GroceryBox", 0) == 0) kind = "grocery box";
  if (name.rfind("Can", 0) == 0) kind = symmetric ? "banded can (symmetric)" : "labelled can";
  if (name.rfind("Bottle", 0) == 0) kind = "plain bottle (symmetric)";
  if (name.rfind("PlainBox", 0) == 0) kind = "plain box (ADD-S)";
  return pair ? kind + ", two side by side" : kind;
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("Level 3 known-object pose benchmark.");
  int seeds = 3, frames = 60, bottles = 0;
  std::string json_path = "object_benchmark.json", cache, hope = "../shared/data/hope_ketchup/textured.obj";
  app.add_option("--seeds", seeds, "scenes (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  app.add_option("--bottles", bottles, "plain-coloured known bottles per scene (use another --cache)");
  bool hard = false;
  app.add_flag("--hard", hard, "touching clutter, plain boxes, a pair, a near-size model (use another --cache)");
  app.add_option("--cache", cache, "folder that keeps the captures between runs");
  app.add_option("--hope", hope, "HOPE ketchup mesh (centimetres); skipped when absent");
  app.add_option("--json", json_path, "where to write the results");
  bool verbose = false;
  app.add_flag("--verbose", verbose,
               "print every true object's multi-view result (Level 1 poses) and every false positive");
  CLI11_PARSE(app, argc, argv);
  const bool with_hope = std::filesystem::exists(hope);

  const std::filesystem::path scratch =
      cache.empty() ? std::filesystem::temp_directory_path() / "mvf_object_benchmark" : std::filesystem::path(cache);
  std::vector<Source> sources;
  sources.push_back({"textured-model detector", true, {}});
  const auto simulated = [](double px, double missing, double outliers) {
    mvf::DetectionNoiseOptions noise;
    noise.pixel_sigma = px;
    noise.missing_rate = missing;
    noise.outlier_rate = outliers;
    return noise;
  };
  sources.push_back({"simulated 1 px, 10% missing, 5% outliers", false, simulated(1, 0.1, 0.05)});
  sources.push_back({"simulated 3 px, 20% missing, 10% outliers", false, simulated(3, 0.2, 0.1)});
  sources.push_back({"simulated 6 px, 30% missing, 20% outliers", false, simulated(6, 0.3, 0.2)});
  sources.push_back({"shape detector", false, {}, true, false});
  sources.push_back({"combined (textured + shape)", true, {}, false, true});
  std::map<std::string, Tally> single, multi, multi_level1;
  double template_s = 0, detect_s = 0, shape_s = 0, combined_shape_s = 0;
  const mvf::PoseFusionOptions fusion_options;

  for (int seed = 1; seed <= seeds; ++seed) {
    const std::filesystem::path capture_folder = scratch / ("scene_" + std::to_string(seed));
    if (!std::filesystem::exists(capture_folder / "scene.json")) {
      mvf::SynthOptions synth;
      synth.seed = seed;
      synth.num_frames = frames;
      synth.num_known_boxes = 3;
      synth.num_known_cans = 2;
      synth.num_known_bottles = bottles;
      synth.layout.num_primitives = 4;
      if (hard) {
        synth.num_known_boxes = 2;
        synth.num_known_cans = 1;
        synth.num_known_plain_boxes = 2;
        synth.num_known_pairs = 1;
        synth.near_size_decoy = true;
        synth.layout.num_primitives = 3;
        synth.layout.clutter = mvf::Clutter::kTouching;
      }
      if (with_hope) synth.models.push_back({hope, 0.01, "Ketchup", "none"});
      mvf::Synthesize(synth, capture_folder, /*overwrite=*/true);
    }
    const std::filesystem::path level1_out = scratch / ("level1_" + std::to_string(seed));
    if (!std::filesystem::exists(level1_out / "scene_model.json")) {
      mvf::PipelineOptions level1;
      level1.levels = {1};
      mvf::RunPipeline(capture_folder, level1_out, level1);
    }
    std::vector<mvf::Rigid3d> refined;
    for (const mvf::SceneFrame& frame : mvf::ReadSceneModel(level1_out / "scene_model.json").frames) {
      refined.push_back(frame.world_from_camera);
    }
    const mvf::Capture capture = mvf::ReadCapture(capture_folder, {.check_images = false});
    const mvf::GroundTruth truth = mvf::ReadGroundTruth(capture_folder / "groundtruth.json", capture.frames.size());
    const std::vector<std::vector<int>> visible = mvf::ReadTrueVisiblePixels(capture_folder);
    const std::vector<cv::Mat> images = mvf::ReadCaptureImages(capture);
    const std::vector<mvf::ObjectModel> models = mvf::LoadObjectModels(capture);
    mvf::Rng sample_rng(seed);
    std::vector<mvf::PoseEvalModel> eval_models = mvf::MakePoseEvalModels(models, 0.005, sample_rng);
    for (mvf::PoseEvalModel& model : eval_models) model.symmetric |= model.name.rfind("PlainBox", 0) == 0;
    const auto model_of = [&](const std::string& name) -> const mvf::ObjectModel& {
      return *mvf::FindObjectModel(models, name);
    };
    const std::vector<mvf::Camera> cameras = capture.Cameras();
    const std::vector<mvf::Rigid3d> kinematic = capture.WorldFromCameras();
    std::vector<mvf::PoseInstance> world_truth;
    for (const mvf::GroundTruthObject& object : truth.objects) world_truth.push_back({object.name, object.world_from_object});
    const auto kind_of = [&](const std::string& name) {
      const bool pair = std::count_if(truth.objects.begin(), truth.objects.end(),
                                      [&](const mvf::GroundTruthObject& o) { return o.name == name; }) > 1;
      return Kind(name, model_of(name).symmetry == mvf::Symmetry::kCylindrical, pair);
    };
    const std::size_t n = capture.frames.size();
    // The true pose of every known object in every camera: the simulator's input and the single
    // views' truth.
    std::vector<std::vector<mvf::Rigid3d>> camera_from_object(n);
    for (std::size_t f = 0; f < n; ++f) {
      for (const mvf::GroundTruthObject& object : truth.objects) {
        camera_from_object[f].push_back(truth.world_from_camera[f].Inverse() * object.world_from_object);
      }
    }

    // Textured-model templates once per scene, detections of every frame in parallel.
    std::vector<std::vector<mvf::CuboidDetection>> textured(n);
    double textured_s = 0;
    {
      mvf::Timer timer;
      const mvf::TexturedModelDetector detector(models, {});
      template_s += detector.TemplateSeconds();
      mvf::Timer detect_timer;
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t f) { textured[f] = detector.Detect(f, images[f], cameras[f]); });
      detect_s += detect_timer.ElapsedSeconds();
      textured_s = timer.ElapsedSeconds();
    }
    // The shape detector on Level 1's outputs, once per scene.
    const mvf::Level1Outputs level1_outputs = mvf::ReadLevel1Outputs(level1_out, n);
    const mvf::ObjectPosesOptions object_options;
    const mvf::ShapeEvidence evidence = mvf::MakeShapeEvidence(level1_outputs.cloud, level1_outputs.depth_maps, cameras, refined, images,
                                                               mvf::PipelineOptions().shapes.refinement.table);
    const mvf::ShapeDetectionResult by_shape = mvf::DetectObjectsByShape(evidence, models, object_options.shape);
    shape_s += by_shape.seconds;
    if (verbose) std::fprintf(stderr, "  %s\n", by_shape.BriefReport().c_str());
    std::vector<mvf::FusedObject> textured_level1;  // the textured detector's fused objects on Level 1's poses
    double textured_fusion_s = 0;
    for (std::size_t s = 0; s < sources.size(); ++s) {
      const Source& source = sources[s];
      if (!source.PerView()) {
        // Combined, as `run` does it: the shape detector searches what the fused objects leave.
        const mvf::ShapeDetectionResult rest =
            source.shape ? mvf::ShapeDetectionResult{} : mvf::DetectObjectsByShape(evidence, models, object_options.shape, textured_level1);
        const std::vector<mvf::FusedObject> objects =
            source.shape ? by_shape.objects : mvf::CombineObjects(rest.confirmed_known, rest.objects, models, object_options.shape.max_overlap);
        std::vector<mvf::PoseInstance> predicted;
        for (const mvf::FusedObject& object : objects) predicted.push_back({object.name, object.world_from_object});
        Tally& tally = multi_level1[source.name];
        tally.parts.push_back(mvf::EvaluatePoses(world_truth, predicted, eval_models));
        tally.seconds += source.shape ? by_shape.seconds : textured_s + textured_fusion_s + rest.seconds;
        if (source.combined) combined_shape_s += rest.seconds;
        ++tally.scenes;
        for (const mvf::PoseMatch& match : tally.parts.back().matches) {
          tally.errors_by_kind[kind_of(world_truth[match.truth].name)].push_back(match.add_m);
          if (verbose) {
            std::fprintf(stderr, "  %s | %-8s ADD %6.1f mm rot %5.2f deg score %.2f views %d\n", source.name.c_str(),
                         world_truth[match.truth].name.c_str(), 1000 * match.add_m, match.rotation_deg,
                         match.predicted >= 0 ? objects[match.predicted].score : 0.0,
                         match.predicted >= 0 ? objects[match.predicted].views : 0);
          }
        }
        if (verbose) {
          for (std::size_t i = 0; i < objects.size(); ++i) {
            const auto& matches = tally.parts.back().matches;
            if (std::any_of(matches.begin(), matches.end(), [&](const mvf::PoseMatch& m) { return m.predicted == static_cast<int>(i); })) continue;
            const mvf::FusedObject& f = objects[i];
            std::fprintf(stderr, "  %s | false positive %s (%s) at (%.3f %.3f %.3f) views %d score %.2f\n", source.name.c_str(),
                         f.name.c_str(), f.source.c_str(), f.world_from_object.translation.x(), f.world_from_object.translation.y(),
                         f.world_from_object.translation.z(), f.views, f.score);
          }
        }
        continue;
      }
      std::vector<std::vector<mvf::CuboidDetection>> simulated;
      if (!source.textured) {
        simulated.resize(n);
        for (std::size_t f = 0; f < n; ++f) {
          mvf::Rng rng(mvf::Rng::DeriveSeed(seed * 100 + s, f));
          std::vector<mvf::TrueObjectInView> objects;
          for (std::size_t k = 0; k < truth.objects.size(); ++k) {
            objects.push_back({truth.objects[k].name, camera_from_object[f][k], model_of(truth.objects[k].name).keypoints,
                               visible[f][k]});
          }
          simulated[f] = mvf::SimulateDetections(cameras[f], objects, source.noise, rng);
        }
      }
      const std::vector<std::vector<mvf::CuboidDetection>>& detections = source.textured ? textured : simulated;
      const double detection_s = source.textured ? textured_s : 0.0;
      // Single view: each detection's PnP pose in its camera against the objects visible there.
      mvf::Timer timer;
      for (std::size_t f = 0; f < n; ++f) {
        std::vector<mvf::PoseInstance> view_truth, predicted;
        for (std::size_t k = 0; k < truth.objects.size(); ++k) {
          if (visible[f][k] < mvf::DetectionNoiseOptions().min_visible_pixels) continue;
          view_truth.push_back({truth.objects[k].name, camera_from_object[f][k]});
        }
        for (const mvf::CuboidDetection& d : detections[f]) {
          if (const auto pose = mvf::EstimateCuboidPose(d, cameras[f], model_of(d.object).keypoints)) {
            predicted.push_back({d.object, *pose});
          }
        }
        single[source.name].parts.push_back(mvf::EvaluatePoses(view_truth, predicted, eval_models));
      }
      single[source.name].seconds += detection_s / n + timer.ElapsedSeconds() / n;
      ++single[source.name].scenes;
      // Multi-view fusion on the kinematic poses and on Level 1's.
      for (const bool on_level1 : {false, true}) {
        std::vector<mvf::DetectionView> views(n);
        for (std::size_t f = 0; f < n; ++f) views[f] = {cameras[f], on_level1 ? refined[f] : kinematic[f], detections[f]};
        const mvf::PoseFusionResult fused = mvf::FusePoses(views, models, fusion_options);
        std::vector<mvf::PoseInstance> predicted;
        for (const mvf::FusedObject& object : fused.objects) predicted.push_back({object.name, object.world_from_object});
        Tally& tally = (on_level1 ? multi_level1 : multi)[source.name];
        tally.parts.push_back(mvf::EvaluatePoses(world_truth, predicted, eval_models));
        if (on_level1 && source.textured) {
          textured_level1 = fused.objects;
          textured_fusion_s = fused.time_s;
        }
        tally.seconds += detection_s + fused.time_s;
        ++tally.scenes;
        if (!on_level1) continue;
        for (const mvf::PoseMatch& match : tally.parts.back().matches) {
          tally.errors_by_kind[kind_of(world_truth[match.truth].name)].push_back(match.add_m);
        }
        if (!verbose) continue;
        const mvf::PoseMetrics& m = tally.parts.back();
        std::vector<bool> matched(fused.objects.size(), false);
        for (const mvf::PoseMatch& match : m.matches) {
          const mvf::FusedObject* f = match.predicted >= 0 ? &fused.objects[match.predicted] : nullptr;
          if (f) matched[match.predicted] = true;
          std::fprintf(stderr, "  %s | %-8s ADD %6.1f mm rot %5.2f deg views %2d/%2d score %.2f rms %.1f px\n",
                       source.name.c_str(), world_truth[match.truth].name.c_str(), 1000 * match.add_m, match.rotation_deg,
                       f ? f->views : 0, f ? f->candidates : 0, f ? f->score : 0.0, f ? f->rms_reprojection_px : 0.0);
        }
        for (std::size_t i = 0; i < fused.objects.size(); ++i) {
          if (matched[i]) continue;
          const mvf::FusedObject& f = fused.objects[i];
          std::fprintf(stderr, "  %s | false positive %s at (%.3f %.3f %.3f) views %d/%d score %.2f\n", source.name.c_str(),
                       f.name.c_str(), f.world_from_object.translation.x(), f.world_from_object.translation.y(),
                       f.world_from_object.translation.z(), f.views, f.candidates, f.score);
        }
      }
    }
    std::fprintf(stderr, "seed %d done (%zu known objects)\n", seed, truth.objects.size());
  }

  mvf::TextTable table({"detections", "method", "ADD AUC", "acc < 2 cm", "rot err deg", "trans err mm", "false pos / scene",
                        "time s"});
  nlohmann::json json;
  for (const Source& source : sources) {
    for (const int variant : {0, 1, 2}) {
      if (!source.PerView() && variant != 2) continue;
      const Tally& tally = (variant == 0 ? single : variant == 1 ? multi : multi_level1)[source.name];
      const mvf::PoseMetrics pooled = mvf::PoolPoseMetrics(tally.parts);
      const double scenes = std::max(1, tally.scenes);
      const std::string method = variant == 0   ? "single view"
                                 : variant == 1 ? "multi-view, kinematic poses"
                                                : "multi-view, Level 1 poses";
      const std::string time_note = variant == 0 ? "per view" : "per scene";
      table.AddRow({source.name, method, mvf::FormatFixed(pooled.auc, 3), mvf::FormatFixed(pooled.accuracy_2cm, 3),
                    mvf::FormatFixed(pooled.median_rotation_deg, 2), mvf::FormatFixed(1000 * pooled.median_translation_m, 1),
                    mvf::FormatFixed(pooled.num_false_positives / scenes, 1),
                    mvf::FormatFixed(tally.seconds / scenes, 3) + " " + time_note});
      json[source.name][method] = {{"add_auc", pooled.auc},
                                   {"accuracy_2cm", pooled.accuracy_2cm},
                                   {"median_rotation_deg", pooled.median_rotation_deg},
                                   {"median_translation_m", pooled.median_translation_m},
                                   {"false_positives_per_scene", pooled.num_false_positives / scenes},
                                   {"true_instances", pooled.num_truth},
                                   {"seconds", tally.seconds / scenes}};
    }
  }
  std::printf("%d scenes, %d frames each, %s%s\n%s", seeds, frames,
              with_hope ? "with the HOPE ketchup" : "without the HOPE ketchup", hard ? ", hard scenes (--hard)" : "",
              table.ToString().c_str());
  mvf::TextTable kinds({"detections", "object kind (multi-view, Level 1 poses)", "instances", "found", "acc < 2 cm",
                        "median ADD mm (found)"});
  for (const Source& source : sources) {
    for (const auto& [kind, errors] : multi_level1[source.name].errors_by_kind) {
      std::vector<double> found;
      for (double e : errors) {
        if (std::isfinite(e)) found.push_back(e);
      }
      std::sort(found.begin(), found.end());
      kinds.AddRow({source.name, kind, std::to_string(errors.size()),
                    mvf::FormatFixed(found.size() / static_cast<double>(errors.size()), 2),
                    mvf::FormatFixed(mvf::AccuracyAt(errors, 0.02), 2),
                    found.empty() ? "-" : mvf::FormatFixed(1000 * found[found.size() / 2], 1)});
      json[source.name]["by_kind"][kind] = {{"instances", errors.size()},
                                            {"accuracy_2cm", mvf::AccuracyAt(errors, 0.02)}};
    }
  }
  std::printf("%s", kinds.ToString().c_str());
  std::printf("textured-model detector: templates %.2f s, detection %.2f s per scene (all frames, parallel); shape detector %.2f s per scene alone, %.2f s after the textured detector\n",
              template_s / seeds, detect_s / seeds, shape_s / seeds, combined_shape_s / seeds);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak memory %.2f GiB\n", usage.ru_maxrss / (1024.0 * 1024.0));
  json["seeds"] = seeds;
  json["hard"] = hard;
  json["frames"] = frames;
  json["template_s"] = template_s / seeds;
  json["detection_s"] = detect_s / seeds;
  json["shape_detection_s"] = shape_s / seeds;
  json["shape_detection_after_textured_s"] = combined_shape_s / seeds;
  mvf::WriteJsonAtomically(json_path, json);
  return 0;
}
