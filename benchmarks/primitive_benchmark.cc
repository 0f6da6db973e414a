// Level 2 suite: generated 60-frame 640x480 tabletops at three clutter levels (several seeds
// each), Level 1 by `mvfusion run --levels 1`, then Level 2 from its cloud, depth maps and poses:
// our multi-view voting (M), the majority-voting baseline (M_s) and the best single view, each
// with and without the depth refinement (the paper's DR ablation). Per clutter level and method:
// detection rate, false positives per scene (predictions on no true primitive and no known
// object), type accuracy, ADD-S AUC of the fitted solids and of the segmented regions, accuracy at
// 2 cm, median size error, and Level 2 wall time; and M without our free-space test, without
// the type chosen by the fits (primitive_shapes.h: the class's solid only), without the split of
// touching objects at their footprints' necks, without the fragment merge, without the pieces'
// merge (primitive_shapes.h: overlapping solids, and cylinders on one axis line, joined), and with
// Level 1's normals instead of the depth refinement's. Writes JSON.
// --real-shapes makes every unknown object a real shape (synth/layout.h: bottles, rounded boxes,
// tapered cans, leaning boxes, scored against their best-fitting primitives) and adds M's
// detection and type accuracy per kind.
//   build/benchmarks/primitive_benchmark [--seeds 5] [--frames 60] [--clutter sparse,default,touching]
//     [--real-shapes] [--cache DIR] [--json out.json] [--details] [--shapes-config F.json] [--ours-only]
// --cache keeps each scene's capture and Level 1 output in DIR and reuses them on the next run.

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mvf/eval/primitive_metrics.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/json_fields.h"
#include "mvf/scene/pipeline.h"
#include "mvf/shapes/primitive_shapes.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

constexpr const char* kWithoutTypeByFit = " without type by fit";
constexpr const char* kWithoutTouchingSplit = " without touching split";
constexpr const char* kWithoutNotchCut = " without notch cut";
constexpr const char* kWithoutFragmentMerge = " without fragment merge";
constexpr const char* kWithoutPiecesMerge = " without pieces' merge";
constexpr const char* kWithLevel1Normals = " with Level 1's normals";

// Per kind of object (GroundTruthPrimitive::kind), for M.
struct KindScore {
  int objects = 0, detected = 0, right_type = 0;
};

struct Score {
  double detected = 0, truth = 0, false_positives = 0, right_type = 0, add_s_auc = 0, segmentation_auc = 0;
  double add_s_2cm = 0, size_error_mm = 0, seconds = 0;
  int scenes = 0;
  void Add(const mvf::PrimitiveMetrics& m, double s) {
    detected += m.num_detected;
    truth += m.num_truth;
    false_positives += m.num_false_positives;
    right_type += m.type_accuracy * m.num_detected;
    add_s_auc += m.add_s.auc;
    segmentation_auc += m.segmentation.auc;
    add_s_2cm += m.add_s_accuracy_2cm;
    size_error_mm += std::isfinite(m.median_size_error_m) ? 1000 * m.median_size_error_m : 0;
    seconds += s;
    ++scenes;
  }
};

mvf::PrimitiveMetrics Evaluate(const std::vector<mvf::FittedPrimitive>& fitted, const std::vector<mvf::Primitive>& truth,
                               const std::vector<mvf::Primitive>& known, const mvf::TablePlane& table) {
  std::vector<mvf::Primitive> predicted;
  std::vector<std::vector<Eigen::Vector3d>> regions;
  for (const mvf::FittedPrimitive& f : fitted) {
    predicted.push_back(f.shape);
    regions.push_back(f.points);
  }
  return mvf::EvaluatePrimitives(truth, predicted, regions, known, table.plane);
}

std::string Describe(const mvf::Primitive& p) {
  const Eigen::Vector3d& c = p.world_from_shape.translation;
  char text[160];
  std::snprintf(text, sizeof(text), "%s at (%.3f, %.3f, %.3f) size (%.3f, %.3f, %.3f)",
                p.type == mvf::Primitive::Type::kCuboid ? "cuboid" : "cylinder", c.x(), c.y(), c.z(), p.size.x(),
                p.size.y(), p.size.z());
  return text;
}

// --details: each true primitive with its match, and each of M's solids, unmatched ones marked.
void PrintDetails(const std::string& clutter, int seed, const mvf::PrimitiveMetrics& metrics,
                  const mvf::GroundTruth& truth, const std::vector<mvf::FittedPrimitive>& fitted) {
  std::fprintf(stderr, "%s seed %d\n", clutter.c_str(), seed);
  std::vector<bool> matched(fitted.size(), false);
  for (std::size_t i = 0; i < metrics.matches.size(); ++i) {
    const mvf::PrimitiveMatch& m = metrics.matches[i];
    if (m.prediction >= 0) matched[m.prediction] = true;
    std::fprintf(stderr, "  truth %zu %s %s: %s, coverage %.2f, volume ratio %.2f, match %d%s\n", i,
                 truth.primitives[i].kind.c_str(), Describe(truth.primitives[i].shape).c_str(),
                 m.detected ? "detected" : "missed", m.coverage, m.volume_ratio, m.prediction,
                 m.detected && !m.type_correct ? ", wrong type" : "");
  }
  for (std::size_t k = 0; k < fitted.size(); ++k) {
    std::fprintf(stderr, "  solid %zu %s, %d views, score %.2f, %zu points%s\n", k, Describe(fitted[k].shape).c_str(),
                 fitted[k].views, fitted[k].score, fitted[k].points.size(), matched[k] ? "" : ", unmatched");
  }
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("Level 2 primitive-shape benchmark.");
  int seeds = 5, frames = 60;
  std::vector<std::string> clutters = {"sparse", "default", "touching"};
  std::string json_path = "primitive_benchmark.json", cache, shapes_config;
  bool real_shapes = false, details = false, ours_only = false;
  app.add_option("--seeds", seeds, "scenes per clutter level (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  app.add_option("--clutter", clutters, "clutter levels")->delimiter(',');
  app.add_flag("--real-shapes", real_shapes,
               "every unknown object a real shape (bottle, rounded box, tapered can, leaning box) instead of a perfect primitive");
  app.add_option("--cache", cache, "folder that keeps the captures and Level 1 outputs between runs");
  app.add_option("--json", json_path, "where to write the results");
  app.add_flag("--details", details,
               "print M's solids and the true primitives of each scene to stderr (unmatched solids: false positives "
               "or known objects)");
  app.add_option("--shapes-config", shapes_config,
                 "JSON of PrimitiveShapesOptions for every row (as `shapes` in run --config), over the defaults");
  app.add_flag("--ours-only", ours_only, "only M's row as run: no baselines, no step switched off (for tuning)");
  CLI11_PARSE(app, argc, argv);

  const std::filesystem::path scratch =
      cache.empty() ? std::filesystem::temp_directory_path() / "mvf_primitive_benchmark" : std::filesystem::path(cache);
  // What run --config does with its `shapes`: the options it names over the defaults.
  mvf::PrimitiveShapesOptions options;
  if (!shapes_config.empty()) {
    const nlohmann::json given{{"shapes", mvf::ReadJsonFile(shapes_config)}};
    options = mvf::PipelineOptionsFromJson(given, shapes_config).shapes;
  }
  const std::vector<std::string> methods = {"M: sequential voting (ours)", "M_s: majority voting", "single view (best)"};
  std::map<std::string, std::map<std::string, Score>> scores;  // clutter -> method (+ DR) -> score
  std::map<std::string, std::map<std::string, KindScore>> kinds;  // clutter -> kind -> M's score
  std::vector<std::string> labels;  // the clutter column
  nlohmann::json json;
  for (const std::string& clutter_name : clutters) {
    std::optional<mvf::Clutter> clutter;
    try {
      clutter = mvf::ParseEnum<mvf::Clutter>(clutter_name);
    } catch (const std::runtime_error& error) {
      std::fprintf(stderr, "--clutter: %s\n", error.what());
      return 2;
    }
    const std::string label = clutter_name + (real_shapes ? ", real shapes" : "");
    labels.push_back(label);
    for (int seed = 1; seed <= seeds; ++seed) {
      const std::filesystem::path folder = scratch / (clutter_name + (real_shapes ? "_real_" : "_") + std::to_string(seed));
      const std::filesystem::path capture_folder = folder / "capture", out = folder / "out";
      if (!std::filesystem::exists(out / "scene_model.json")) {
        mvf::SynthOptions synth;
        synth.seed = seed;
        synth.num_frames = frames;
        synth.layout.clutter = *clutter;
        synth.layout.real_shape_fraction = real_shapes ? 1 : 0;
        mvf::Synthesize(synth, capture_folder, /*overwrite=*/true);
        mvf::PipelineOptions level1;
        level1.levels = {1};
        mvf::RunPipeline(capture_folder, out, level1);
      }
      const mvf::Capture capture = mvf::ReadCapture(capture_folder, {.check_images = false});
      const mvf::GroundTruth truth = mvf::ReadGroundTruth(capture_folder / "groundtruth.json", capture.frames.size());
      std::vector<mvf::Primitive> true_shapes;
      for (const mvf::GroundTruthPrimitive& p : truth.primitives) true_shapes.push_back(p.shape);
      const std::vector<mvf::Primitive> known = mvf::KnownObjectSolids(capture, truth);
      const mvf::Level1Outputs level1 = mvf::ReadLevel1Outputs(out, capture.frames.size());
      const mvf::PointCloud& cloud = level1.cloud;
      const std::vector<mvf::FusedDepthMap>& depth_maps = level1.depth_maps;
      std::vector<mvf::Rigid3d> poses;
      for (const mvf::SceneFrame& frame : level1.model.frames) poses.push_back(frame.world_from_camera);
      const std::vector<mvf::Camera> cameras = capture.Cameras();
      // The variants: as run; without the depth refinement of the virtual views (the paper's DR
      // ablation); without our free-space test, the type chosen by the fits, the touching split,
      // its notch cut, the fragment merge, the pieces' merge or the refinement's normals (M only).
      // Each turns one step off; `baselines`: the M_s and single-view rows run too.
      struct Variant {
        std::string suffix;
        bool refine = true, free_space = true, type_by_fit = true, split = true, notch_cut = true, fragments = true,
             pieces = true, normals = true, baselines = false;
      };
      for (const Variant& v : {Variant{.suffix = "", .baselines = true},
                               Variant{.suffix = " without DR", .refine = false, .baselines = true},
                               Variant{.suffix = " without free-space test", .free_space = false},
                               Variant{.suffix = kWithoutTypeByFit, .type_by_fit = false},
                               Variant{.suffix = kWithoutTouchingSplit, .split = false},
                               Variant{.suffix = kWithoutNotchCut, .notch_cut = false},
                               Variant{.suffix = kWithoutFragmentMerge, .fragments = false},
                               Variant{.suffix = kWithoutPiecesMerge, .pieces = false},
                               Variant{.suffix = kWithLevel1Normals, .normals = false}}) {
        if (ours_only && !v.suffix.empty()) continue;
        const bool baselines = v.baselines && !ours_only;
        mvf::PrimitiveShapesOptions variant = options;
        // Each variant turns its step off, leaving --shapes-config's choice otherwise.
        if (!v.refine) variant.refinement.refine = false;
        if (!v.free_space) variant.refinement.free_space_views = 0;
        if (!v.type_by_fit) variant.type_switch_margin = 1;
        if (!v.split) variant.split_touching = false;
        if (!v.notch_cut) variant.footprint_split.min_notch_m = 0;
        if (!v.fragments) variant.merge_fragments = false;
        if (!v.pieces) variant.merge_pieces = false;
        if (!v.normals) variant.refinement.normal_radius_m = 0;
        const std::string& dr = v.suffix;
        mvf::Timer timer;
        const mvf::DepthRefinementResult refinement = mvf::RefineDepth(cloud, cameras, poses, depth_maps, variant.refinement);
        if (!refinement.table) {
          std::fprintf(stderr, "%s seed %d: no table plane\n", clutter_name.c_str(), seed);
          return 1;
        }
        const mvf::TablePlane& table = *refinement.table;
        std::vector<mvf::InstancePoints> points;
        const std::unique_ptr<mvf::PrimitiveSegmenter> segmenter =
            variant.segmentation.Make();
        mvf::SegmentViews(refinement.views, table, *segmenter, &points);
        const double shared_s = timer.ElapsedSeconds();
        for (const mvf::VotingMethod method : {mvf::VotingMethod::kSequential, mvf::VotingMethod::kMajority}) {
          if (method == mvf::VotingMethod::kMajority && !baselines) continue;
          timer.Restart();
          variant.voting.method = method;
          mvf::MultiViewVotingResult voting = mvf::VoteMultiView(points, variant.voting);
          mvf::FilterByDetectionShare(refinement.views, variant.voting.min_view_share, &voting.objects);
          const std::vector<mvf::FittedPrimitive> fitted =
              mvf::FitMergedObjects(voting.objects, refinement.object_cloud, table, variant);
          const double seconds = shared_s + timer.ElapsedSeconds();
          const std::string name = (method == mvf::VotingMethod::kSequential ? methods[0] : methods[1]) + dr;
          const mvf::PrimitiveMetrics metrics = Evaluate(fitted, true_shapes, known, table);
          scores[label][name].Add(metrics, seconds);
          if (name != methods[0]) continue;
          if (details) PrintDetails(clutter_name, seed, metrics, truth, fitted);
          for (std::size_t i = 0; i < truth.primitives.size(); ++i) {
            KindScore& kind = kinds[label][truth.primitives[i].kind];
            ++kind.objects;
            kind.detected += metrics.matches[i].detected;
            kind.right_type += metrics.matches[i].detected && metrics.matches[i].type_correct;
          }
        }
        if (!baselines) continue;
        // The best single view: the most detections, then the highest ADD-S AUC.
        std::optional<mvf::PrimitiveMetrics> best;
        double best_s = 0;
        for (std::size_t v = 0; v < refinement.views.size(); ++v) {
          mvf::Timer view_timer;
          std::vector<mvf::InstancePoints> view_points;
          for (const mvf::InstancePoints& p : points) {
            if (p.view == static_cast<int>(v)) view_points.push_back(p);
          }
          const std::vector<mvf::FittedPrimitive> fitted = mvf::FitSingleView(view_points, table, variant);
          const double s = view_timer.ElapsedSeconds();
          const mvf::PrimitiveMetrics m = Evaluate(fitted, true_shapes, known, table);
          if (!best || m.num_detected > best->num_detected ||
              (m.num_detected == best->num_detected && m.add_s.auc > best->add_s.auc)) {
            best = m;
            best_s = s;
          }
        }
        // Its time: refinement and segmentation of one view's share, plus its fits.
        scores[label][methods[2] + dr].Add(*best, shared_s / refinement.views.size() + best_s);
      }
      std::fprintf(stderr, "%s seed %d done\n", clutter_name.c_str(), seed);
    }
  }
  mvf::TextTable table({"clutter", "method", "detection rate", "false pos / scene", "type acc", "ADD-S AUC", "seg AUC",
                        "ADD-S < 2 cm", "size err mm", "Level 2 s"});
  for (const std::string& clutter : labels) {
    for (const std::string& dr : {std::string(""), std::string(" without DR"), std::string(" without free-space test"),
                                  std::string(kWithoutTypeByFit), std::string(kWithoutTouchingSplit),
                                  std::string(kWithoutNotchCut), std::string(kWithoutFragmentMerge),
                                  std::string(kWithoutPiecesMerge), std::string(kWithLevel1Normals)}) {
      for (const std::string& method : methods) {
        if (!scores[clutter].count(method + dr)) continue;
        const Score& s = scores[clutter][method + dr];
        const double n = std::max(1, s.scenes);
        const double rate = s.truth > 0 ? s.detected / s.truth : 0, type = s.detected > 0 ? s.right_type / s.detected : 0;
        table.AddRow({clutter, method + dr, mvf::FormatFixed(rate, 3), mvf::FormatFixed(s.false_positives / n, 2),
                      mvf::FormatFixed(type, 3), mvf::FormatFixed(s.add_s_auc / n, 3),
                      mvf::FormatFixed(s.segmentation_auc / n, 3), mvf::FormatFixed(s.add_s_2cm / n, 3),
                      mvf::FormatFixed(s.size_error_mm / n, 1), mvf::FormatFixed(s.seconds / n, 2)});
        json[clutter][method + dr] = {{"detection_rate", rate},
                                      {"false_positives_per_scene", s.false_positives / n},
                                      {"type_accuracy", type},
                                      {"add_s_auc", s.add_s_auc / n},
                                      {"segmentation_auc", s.segmentation_auc / n},
                                      {"add_s_accuracy_2cm", s.add_s_2cm / n},
                                      {"median_size_error_mm", s.size_error_mm / n},
                                      {"level2_s", s.seconds / n},
                                      {"scenes", s.scenes}};
      }
    }
  }
  std::printf("%d seeds x %zu clutter levels, %d frames each\n%s", seeds, clutters.size(), frames, table.ToString().c_str());
  if (real_shapes) {
    mvf::TextTable by_kind({"clutter", "kind (M: sequential voting)", "objects", "detection rate", "type acc"});
    for (const std::string& clutter : labels) {
      for (const auto& [kind, k] : kinds[clutter]) {
        const double rate = k.objects > 0 ? static_cast<double>(k.detected) / k.objects : 0;
        const double type = k.detected > 0 ? static_cast<double>(k.right_type) / k.detected : 0;
        by_kind.AddRow({clutter, kind, std::to_string(k.objects), mvf::FormatFixed(rate, 3), mvf::FormatFixed(type, 3)});
        json[clutter]["kinds"][kind] = {{"objects", k.objects}, {"detection_rate", rate}, {"type_accuracy", type}};
      }
    }
    std::printf("%s", by_kind.ToString().c_str());
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak memory %.2f GiB\n", usage.ru_maxrss / (1024.0 * 1024.0));
  json["seeds"] = seeds;
  json["frames"] = frames;
  mvf::WriteJsonAtomically(json_path, json);
  return 0;
}
