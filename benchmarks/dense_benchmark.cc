// Level 1 dense suite: a generated 60-frame 640x480 tabletop per seed, our pose refinement, then
// our stereo and fusion from several pose sources side by side, and the baselines: the depth
// maps without the consistency check (single view), and stereo on COLMAP's poses. Per method:
// F-score against the true surface at 2, 5, 10 and 25 mm after moving the cloud by the cameras'
// similarity alignment to the truth (plus the absolute F at 5 mm, and F and recall against the
// part of the true surface that at least two frames see: what the frames allow), depth-map errors
// against the rendered depth, point count and time per stage; writes JSON. The last row gives
// Level 1 in total (refinement + stereo + fusion) and the peak memory of the process.
//   build/benchmarks/dense_benchmark [--seeds 1] [--frames 60] [--path arc] [--dense-config F.json] [--no-colmap]
//     [--ours-only] [--ablations] [--gripper] [--no-camera-mask] [--json out.json]
// --gripper puts the gripper's fingers and a cable in view of every frame (and the share of their
// pixels that got a depth in a column); --no-camera-mask gives the stereo no mask of them.
// --ablations adds one row per step of the stereo and fusion with that step off, or on for a step
// that is off by default (on our refined poses), so that each step is measured on the same scenes.

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "generated_scene.h"
#include "mvf/eval/camera_errors.h"
#include "mvf/eval/depth_errors.h"
#include "mvf/eval/point_cloud_metrics.h"
#include "mvf/geometry/mesh.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/dense_reconstruction.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/scene/pipeline.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

const std::vector<double> kThresholds = {0.002, 0.005, 0.01, 0.025};

struct MethodResult {
  std::vector<double> fscore_aligned = std::vector<double>(kThresholds.size(), 0.0);
  std::vector<double> precision = std::vector<double>(kThresholds.size(), 0.0), recall = precision;
  double fscore_absolute_5mm = 0;
  double recall_table_5mm = 0, recall_objects_5mm = 0;
  // Against the part of the true surface that at least two frames see (recall) and the whole of
  // it (precision): what the stereo loses of what it could reconstruct.
  std::vector<double> recall_seen = std::vector<double>(kThresholds.size(), 0.0), fscore_seen = recall_seen;
  mvf::DepthMapErrors depth;
  double points = 0, pose_s = 0, stereo_s = 0, fusion_s = 0;
  double rig_depth_share = 0;  // with --gripper: the share of the rig's pixels that got a depth
  int runs = 0;
};

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("Level 1 dense reconstruction benchmark.");
  int seeds = 1, frames = 60;
  bool no_colmap = false, ours_only = false, ablations = false, gripper = false, no_camera_mask = false;
  std::string json_path = "dense_benchmark.json", dense_config;
  app.add_option("--seeds", seeds, "scenes (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  std::string path = "arc";
  app.add_option("--path", path, "camera path of the generated scenes: arc, two_heights, spiral or lawnmower");
  app.add_option("--dense-config", dense_config, "JSON of DenseOptions for our rows (as `dense` in run --config)");
  app.add_flag("--no-colmap", no_colmap, "skip the COLMAP-poses row");
  app.add_flag("--gripper", gripper, "the gripper's fingers and a cable in view of every frame");
  app.add_flag("--no-camera-mask", no_camera_mask, "the stereo without Level 1's mask of what moves with the camera");
  app.add_flag("--ours-only", ours_only, "only our row (for tuning)");
  app.add_flag("--ablations", ablations, "add a row per stereo/fusion step with that step switched");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);

  // The mesh has a row of its own unless --dense-config turns it off (run makes it only with --mesh).
  mvf::DenseOptions dense_options;
  dense_options.mesh.enabled = true;
  if (!dense_config.empty()) {
    nlohmann::json options = dense_options;
    options.merge_patch(mvf::ReadJsonFile(dense_config));
    dense_options = mvf::PipelineOptionsFromJson(nlohmann::json{{"dense", options}}, dense_config).dense;
  }
  // Only our row makes the mesh (its own row); the others compare clouds.
  mvf::DenseOptions no_mesh = dense_options;
  no_mesh.mesh.enabled = false;
  mvf::DenseOptions single_view = no_mesh;
  single_view.fusion.min_consistent_views = 0;

  const bool colmap = !no_colmap && !ours_only && mvf::ColmapAvailable();
  const std::string kOurs = "ours: refined poses", kTrue = "ours: true poses (stereo alone)",
                    kKinematic = "ours: kinematic poses (no refinement)", kSingle = "single view: no consistency check",
                    kColmap = "our stereo on COLMAP 3.8 poses",
                    kMesh = "ours: surface mesh (TSDF), sampled every mm";
  // Each step of the stereo and fusion, off: the row's name and the options without it.
  std::vector<std::pair<std::string, mvf::DenseOptions>> ablation_rows;
  if (ablations) {
    // Each as a change to the options' JSON, as a user would make it in --config.
    auto without = [&](const std::string& name, const nlohmann::json& patch) {
      nlohmann::json options = no_mesh;
      options.merge_patch(patch);
      ablation_rows.emplace_back(name, mvf::PipelineOptionsFromJson(nlohmann::json{{"dense", options}}, name).dense);
    };
    without("ablation: no table hypothesis", {{"stereo", {{"plane_sweep", {{"table_hypothesis", false}}}}}});
    // Off by default (Level 2 loses touching objects with them: docs/decisions/, the
    // geometric-consistency and free-space records of 2026-12-22), so their rows turn them on.
    without("variant: free-space test on", {{"fusion", {{"max_free_space_violations", 0}}}});
    without("variant: geometric consistency on", {{"geometric_consistency", true}});
    without("variant: both on", {{"geometric_consistency", true}, {"fusion", {{"max_free_space_violations", 0}}}});
    without("variant: cost-weighted fusion on", {{"fusion", {{"weight_by_cost", true}}}});
  }
  std::vector<std::string> methods = {kOurs};
  if (dense_options.mesh.enabled) methods.push_back(kMesh);
  for (const auto& [name, options] : ablation_rows) methods.push_back(name);
  if (!ours_only) methods.insert(methods.end(), {kTrue, kKinematic, kSingle});
  if (colmap) methods.push_back(kColmap);
  std::map<std::string, MethodResult> results;
  double level1_s = 0, seen_share = 0;
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "mvf_dense_benchmark";
  for (int seed = 1; seed <= seeds; ++seed) {
    mvf::SynthOptions synth;
    synth.seed = seed;
    synth.num_frames = frames;
    synth.path.type = path;
    synth.rig.gripper = synth.rig.cable = gripper;
    const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(synth, scratch);
    const cv::Mat rig = gripper ? mvf::ReadGreyImage(scratch / "truth/rig_mask.png") : cv::Mat();
    const mvf::Capture& capture = scene.capture;
    const mvf::GroundTruth& truth = scene.truth;
    const mvf::PointCloud surface = mvf::ReadPointCloudPly(scratch / truth.surface);
    const Eigen::AlignedBox3d crop = mvf::BoundsWithMargin(surface, 0.05);
    // Every frame's rendered true depth, read once: millimetres for the depth columns, metres for
    // the seen surface.
    std::vector<cv::Mat> true_depths_mm, true_depths;
    for (std::size_t k = 0; k < capture.frames.size(); ++k) {
      true_depths_mm.push_back(mvf::ReadDepthImage(mvf::TrueDepthPath(scratch, k)));
      true_depths.push_back(mvf::MillimetresToDepth(true_depths_mm.back()));
    }
    const mvf::PointCloud seen_surface =
        mvf::SurfaceSeenByViews(surface, scene.cameras, truth.world_from_camera, true_depths, 2);
    seen_share += static_cast<double>(seen_surface.size()) / surface.size() / seeds;
    // The true surface split into the table top (its lowest part) and the objects on it, for
    // recall per part.
    float table_z = std::numeric_limits<float>::max();
    for (const Eigen::Vector3f& p : surface.points) table_z = std::min(table_z, p.z());
    mvf::PointCloud table_surface, object_surface;
    for (const Eigen::Vector3f& p : surface.points) {
      (p.z() < table_z + 0.001f ? table_surface : object_surface).points.push_back(p);
    }
    const std::vector<cv::Mat>& images = scene.images;
    const std::vector<mvf::Camera>& cameras = scene.cameras;
    const std::vector<mvf::Rigid3d>& kinematic = scene.kinematic;
    mvf::Timer timer;
    const mvf::PoseRefinementResult refined = mvf::RefinePoses(images, cameras, kinematic, scene.capture.pose_accuracy, mvf::PoseRefinementOptions());
    const double pose_s = timer.ElapsedSeconds();
    const mvf::CameraMasks masks = no_camera_mask ? mvf::CameraMasks() : refined.camera_masks;

    // The cloud's (or mesh samples') F-scores, aligned and absolute, into `r`.
    auto score = [&](const mvf::PointCloud& cloud, const mvf::CameraErrors& errors, MethodResult& r) {
      mvf::PointCloud aligned = cloud;
      for (Eigen::Vector3f& p : aligned.points) p = (*errors.alignment * p.cast<double>()).cast<float>();
      const std::vector<mvf::FScore> f = mvf::ComputeFScores(aligned, surface, kThresholds, crop);
      const std::vector<mvf::FScore> seen = mvf::ComputeFScores(aligned, seen_surface, kThresholds, crop);
      for (std::size_t k = 0; k < f.size(); ++k) {
        r.fscore_aligned[k] += f[k].fscore / seeds;
        r.precision[k] += f[k].precision / seeds;
        r.recall[k] += f[k].recall / seeds;
        r.recall_seen[k] += seen[k].recall / seeds;
        const double sum = f[k].precision + seen[k].recall;
        r.fscore_seen[k] += (sum > 0 ? 2 * f[k].precision * seen[k].recall / sum : 0.0) / seeds;
      }
      r.fscore_absolute_5mm += mvf::ComputeFScores(cloud, surface, {0.005}, crop)[0].fscore / seeds;
      r.recall_table_5mm += mvf::ComputeFScores(aligned, table_surface, {0.005}, crop)[0].recall / seeds;
      r.recall_objects_5mm += mvf::ComputeFScores(aligned, object_surface, {0.005}, crop)[0].recall / seeds;
      r.points += static_cast<double>(cloud.size()) / seeds;
    };
    auto run = [&](const std::string& method, const std::vector<mvf::Rigid3d>& poses,
                   const mvf::SparseVisibility& sparse, const mvf::DenseOptions& options, double seconds) {
      MethodResult& r = results[method];
      const mvf::DenseResult dense = mvf::ReconstructDense(
          images, cameras, poses, sparse, mvf::DepthRangesFromSparsePoints(poses, sparse), options, {}, masks);
      const mvf::CameraErrors errors = mvf::EvaluateCameraPoses(poses, truth.world_from_camera);
      score(dense.cloud, errors, r);
      for (std::size_t k = 0; k < dense.depth_maps.size(); ++k) {
        mvf::CompareDepthMaps(mvf::DepthToMillimetres(dense.depth_maps[k].depth), true_depths_mm[dense.depth_maps[k].frame],
                              &r.depth);
      }
      if (!rig.empty()) {
        double with_depth = 0, on_rig = 0;
        for (const mvf::FusedDepthMap& map : dense.depth_maps) {
          cv::Mat rig_here;
          cv::resize(rig, rig_here, map.depth.size(), 0, 0, cv::INTER_NEAREST);
          with_depth += cv::countNonZero((map.depth > 0) & (rig_here > 0));
          on_rig += cv::countNonZero(rig_here);
        }
        r.rig_depth_share += (on_rig > 0 ? with_depth / on_rig : 0.0) / seeds;
      }
      r.pose_s += seconds / seeds;
      r.stereo_s += dense.stereo_s / seeds;
      r.fusion_s += dense.fusion_s / seeds;
      if (method == kOurs && !dense.mesh.mesh.vertices.empty()) {
        MethodResult& m = results[kMesh];
        // Its surface, not its vertices: a coarser voxel spaces the vertices wider on the same
        // surface (surface_mesh.h bounds the triangles).
        mvf::Rng rng(1);
        mvf::PointCloud samples;
        samples.points = mvf::SampleSurface(dense.mesh.mesh, 0.001, rng).points;
        score(samples, errors, m);
        m.pose_s += seconds / seeds;
        m.stereo_s += dense.stereo_s / seeds;
        m.fusion_s += (dense.fusion_s + dense.mesh_s) / seeds;
      }
      return dense.stereo_s + dense.fusion_s + dense.mesh_s;
    };
    level1_s += (pose_s + run(kOurs, refined.world_from_camera, refined.visibility, dense_options, pose_s)) / seeds;
    for (const auto& [name, options] : ablation_rows) {
      run(name, refined.world_from_camera, refined.visibility, options, pose_s);
    }
    if (!ours_only) {
      run(kTrue, truth.world_from_camera, refined.visibility, no_mesh, 0);
      run(kKinematic, kinematic, refined.visibility, no_mesh, 0);
      run(kSingle, refined.world_from_camera, refined.visibility, single_view, pose_s);
    }
    if (colmap) {
      std::vector<std::string> names;
      for (const mvf::CaptureFrame& frame : capture.frames) names.push_back(frame.image);
      mvf::ColmapBackendOptions colmap_options;
      colmap_options.matcher = mvf::ColmapMatcher::kSequential;
      const mvf::ColmapBackendResult reference = mvf::RefinePosesWithColmap(
          scratch, names, capture.camera, kinematic, scratch.parent_path() / "mvf_dense_benchmark_colmap", colmap_options);
      run(kColmap, reference.world_from_camera, reference.visibility, no_mesh, reference.seconds);
    }
  }
  std::filesystem::remove_all(scratch);
  std::filesystem::remove_all(scratch.parent_path() / "mvf_dense_benchmark_colmap");
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_gib = usage.ru_maxrss / (1024.0 * 1024.0);

  mvf::TextTable table({"method (" + std::to_string(seeds) + " x " + std::to_string(frames) + " frames)", "F@2mm",
                        "F@5mm", "F@10mm", "F@25mm", "P@5mm", "R@5mm", "P@10mm", "R@10mm", "R@5mm table", "R@5mm objects",
                        "F@5mm seen", "F@10mm seen", "R@10mm seen", "F@5mm abs", "depth median mm",
                        "depth p90 mm", "depth complete", "rig with depth", "points", "poses s", "stereo s",
                        "fusion s"});
  nlohmann::json json = nlohmann::json::array();
  for (const std::string& method : methods) {
    const MethodResult& r = results[method];
    const mvf::ErrorStats depth = mvf::ComputeErrorStats(r.depth.errors_m);
    table.AddRow({method, mvf::FormatFixed(r.fscore_aligned[0], 3), mvf::FormatFixed(r.fscore_aligned[1], 3),
                  mvf::FormatFixed(r.fscore_aligned[2], 3), mvf::FormatFixed(r.fscore_aligned[3], 3),
                  mvf::FormatFixed(r.precision[1], 3), mvf::FormatFixed(r.recall[1], 3),
                  mvf::FormatFixed(r.precision[2], 3), mvf::FormatFixed(r.recall[2], 3),
                  mvf::FormatFixed(r.recall_table_5mm, 3), mvf::FormatFixed(r.recall_objects_5mm, 3),
                  mvf::FormatFixed(r.fscore_seen[1], 3), mvf::FormatFixed(r.fscore_seen[2], 3),
                  mvf::FormatFixed(r.recall_seen[2], 3),
                  mvf::FormatFixed(r.fscore_absolute_5mm, 3), mvf::FormatFixed(1000 * depth.median, 2),
                  mvf::FormatFixed(1000 * depth.p90, 2), mvf::FormatFixed(r.depth.Completeness(), 3),
                  gripper && method != kMesh ? mvf::FormatFixed(r.rig_depth_share, 4) : "-",
                  std::to_string(static_cast<long>(r.points)), mvf::FormatFixed(r.pose_s, 1),
                  mvf::FormatFixed(r.stereo_s, 1), mvf::FormatFixed(r.fusion_s, 1)});
    json.push_back({{"method", method}, {"fscore_aligned", r.fscore_aligned}, {"thresholds_mm", {2, 5, 10, 25}},
                    {"precision", r.precision}, {"recall", r.recall},
                    {"recall_table_5mm", r.recall_table_5mm}, {"recall_objects_5mm", r.recall_objects_5mm},
                    {"fscore_seen", r.fscore_seen}, {"recall_seen", r.recall_seen},
                    {"fscore_absolute_5mm", r.fscore_absolute_5mm}, {"depth_median_mm", 1000 * depth.median},
                    {"depth_p90_mm", 1000 * depth.p90}, {"depth_completeness", r.depth.Completeness()},
                    {"rig_depth_share", r.rig_depth_share},
                    {"points", r.points}, {"poses_s", r.pose_s}, {"stereo_s", r.stereo_s}, {"fusion_s", r.fusion_s}});
  }
  std::printf("%d scenes, %d frames each, path %s\n%s", seeds, frames, path.c_str(), table.ToString().c_str());
  std::printf("true surface seen by at least 2 frames: %.1f%% of its samples (the \"seen\" columns' recall)\n",
              100 * seen_share);
  std::printf("Level 1 in total (our refinement + stereo + fusion): %.1f s wall per scene; peak memory %.2f GiB\n",
              level1_s, peak_gib);
  mvf::WriteJsonAtomically(json_path, {{"benchmark", "dense"}, {"seeds", seeds}, {"frames", frames}, {"path", path},
                                       {"gripper", gripper}, {"camera_mask", !no_camera_mask},
                                       {"level1_s", level1_s}, {"seen_share", seen_share}, {"peak_gib", peak_gib},
                                       {"results", json}});
  std::printf("json: %s\n", json_path.c_str());
  return 0;
}
