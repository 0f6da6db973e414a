// Level 1 pose refinement suite, in seven tables (eight with --gripper-seeds); writes JSON.
// 1. Generated 60-frame 640x480 scenes with the default kinematic noise: per method, camera
//    errors (absolute and after a similarity alignment), the priors used and time. Ours runs
//    with the accuracy the capture states and with it estimated. The information limit (true
//    relative geometry placed by the priors) is the floor no method beats on average.
// 2. One of them with 5 frames made bad (black, blurred to nothing, another scene's image, its
//    neighbour's image, a pose 10 cm off): what became of them, and how far the other 55 poses
//    are from a run without the bad frames, and from one without the 4 that cannot be placed.
// 3. Faults of real rigs against the same scene without them: a camera mount 7 cm / 1 deg from
//    its nominal hand-eye, a lens with k3, a gripper and a cable in view, a backdrop that turns
//    with the camera over a third of the path, a burnt-in clock; the estimated hand-eye offset's
//    error, the frames refined farther from the truth than their kinematic poses. With
//    --gripper-seeds N, the gripper over N scenes: clean, with the rig's true pixels masked, and
//    with the gripper in view.
// 4. How well the priors place the scan in the world frame, against the run's own prediction
//    (placement_accuracy.h), per scene with the arm's errors independent and smooth along the path.
// 5. A 1280x720 capture of 120 frames (--large-seeds: several, pooled).
// 6. A video along the sweep (1000 frames, the arm's errors and the look-at smooth along it): its
//    keyframes refined and the other frames followed from them (scan_keyframes.h), against the
//    keyframes alone as a capture: the errors of both sets and the time.
// 7. When ../shared/data/middlebury is present (real photos with true cameras), each ring with
//    its true cameras perturbed like an arm per axis (0.5 deg / 5 mm and 1 deg / 10 mm, plus a
//    constant hand-eye error of the same size), with the accuracy stated and estimated; and the
//    true cameras under loose priors (where the images' own optimum lies). With COLMAP, its
//    known-pose recipe on each.
//   build/benchmarks/pose_benchmark [--seeds 3] [--frames 60] [--middlebury DIR] [--no-colmap]
//                                   [--no-large] [--no-bad-frames] [--no-faults] [--placement-seeds 4]
//                                   [--video-frames 1000] [--gripper-seeds 0] [--json out.json]

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "generated_scene.h"
#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/recon/scan_keyframes.h"
#include "mvf/synth/pose_noise.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

struct MethodErrors {
  std::vector<double> rotation_deg, translation_m, aligned_rotation_deg, aligned_translation_m;
  double seconds = 0;
  std::vector<double> prior_rotation_deg, prior_translation_m;  // the accuracy the priors used, per scene
  void Add(const mvf::CameraErrors& errors) {
    rotation_deg.insert(rotation_deg.end(), errors.rotation_deg.begin(), errors.rotation_deg.end());
    translation_m.insert(translation_m.end(), errors.translation_m.begin(), errors.translation_m.end());
    aligned_rotation_deg.insert(aligned_rotation_deg.end(), errors.aligned_rotation_deg.begin(),
                                errors.aligned_rotation_deg.end());
    aligned_translation_m.insert(aligned_translation_m.end(), errors.aligned_translation_m.begin(),
                                 errors.aligned_translation_m.end());
  }
};

struct Ring {
  std::string name;
  std::filesystem::path folder;
  std::vector<std::string> image_names;  // in `folder`
  std::vector<cv::Mat> images;
  std::vector<mvf::Camera> cameras;
  std::vector<mvf::Rigid3d> truth;
};

// A Middlebury "*_par.txt": a count, then per image "name k11..k33 r11..r33 t1 t2 t3" with
// x ~ K (R X + t).
Ring ReadMiddleburyRing(const std::filesystem::path& folder) {
  Ring ring;
  ring.name = folder.filename().string();
  ring.folder = folder;
  std::filesystem::path par;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().string().ends_with("_par.txt")) par = entry.path();
  }
  std::istringstream stream(mvf::ReadFileToString(par));
  int count = 0;
  stream >> count;
  for (int i = 0; i < count; ++i) {
    std::string name;
    double k[9], r[9], t[3];
    stream >> name;
    for (double& v : k) stream >> v;
    for (double& v : r) stream >> v;
    for (double& v : t) stream >> v;
    if (!stream) throw std::runtime_error(par.string() + ": cannot parse camera " + std::to_string(i));
    ring.image_names.push_back(name);
    ring.images.push_back(mvf::ReadColorImage(folder / name));
    mvf::Camera camera;
    camera.width = ring.images.back().cols;
    camera.height = ring.images.back().rows;
    camera.fx = k[0];
    camera.fy = k[4];
    camera.cx = k[2];
    camera.cy = k[5];
    ring.cameras.push_back(camera);
    Eigen::Matrix3d rotation;
    rotation << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    ring.truth.push_back(mvf::Rigid3d(Eigen::Quaterniond(rotation), Eigen::Vector3d(t[0], t[1], t[2])).Inverse());
  }
  return ring;
}

// One table row of camera errors and the same as JSON.
struct ErrorRow {
  std::vector<std::string> cells;
  nlohmann::json json;
};

// The mean of `values` (0 when empty).
double Mean(const std::vector<double>& values) {
  return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

ErrorRow MakeErrorRow(const std::string& method, const MethodErrors& e) {
  const mvf::ErrorStats r = mvf::ComputeErrorStats(e.rotation_deg), t = mvf::ComputeErrorStats(e.translation_m);
  const mvf::ErrorStats ar = mvf::ComputeErrorStats(e.aligned_rotation_deg);
  const mvf::ErrorStats at = mvf::ComputeErrorStats(e.aligned_translation_m);
  const std::string priors = e.prior_rotation_deg.empty() ? "-"
                                                          : mvf::FormatFixed(Mean(e.prior_rotation_deg), 3) + " / " +
                                                                mvf::FormatFixed(1000 * Mean(e.prior_translation_m), 2);
  return {{method, mvf::FormatFixed(r.median, 3), mvf::FormatFixed(r.p90, 3), mvf::FormatFixed(1000 * t.median, 2),
           mvf::FormatFixed(1000 * t.p90, 2), mvf::FormatFixed(ar.median, 3), mvf::FormatFixed(1000 * at.median, 2),
           priors, mvf::FormatFixed(e.seconds, 2)},
          {{"method", method}, {"rotation_deg_median", r.median}, {"rotation_deg_p90", r.p90},
           {"position_mm_median", 1000 * t.median}, {"position_mm_p90", 1000 * t.p90},
           {"aligned_rotation_deg_median", ar.median}, {"aligned_position_mm_median", 1000 * at.median},
           {"prior_rotation_deg", Mean(e.prior_rotation_deg)}, {"prior_translation_mm", 1000 * Mean(e.prior_translation_m)},
           {"time_s", e.seconds}}};
}

const std::vector<std::string> kErrorColumns = {"rot median deg", "rot p90", "pos median mm", "pos p90",
                                                "aligned rot median deg", "aligned pos median mm",
                                                "priors deg / mm", "time s"};

std::string LeftOutList(const mvf::PoseRefinementResult& result, bool replaced) {
  std::string list;
  for (std::size_t f = 0; f < result.frames.size(); ++f) {
    if (replaced ? result.frames[f].prior_replaced : !result.frames[f].registered) {
      list += (list.empty() ? "" : " ") + std::to_string(f);
    }
  }
  return list.empty() ? "none" : list;
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("Pose refinement benchmark.");
  int seeds = 3, frames = 60;
  std::string middlebury = "../shared/data/middlebury";
  std::string json_path = "pose_benchmark.json";
  bool no_colmap = false, no_large = false, no_bad_frames = false, no_faults = false;
  int placement_seeds = 4, video_frames = 1000, large_seeds = 1, gripper_seeds = 0;
  app.add_option("--seeds", seeds, "scenes (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  app.add_option("--json", json_path, "where to write the results");
  app.add_option("--middlebury", middlebury, "folder of Middlebury rings (skipped when absent)");
  app.add_flag("--no-colmap", no_colmap, "leave the COLMAP rows out (they take most of the time)");
  app.add_flag("--no-large", no_large, "leave the 1280x720, 120-frame capture out");
  app.add_option("--large-seeds", large_seeds, "1280x720 captures (seeds 1..N), their errors pooled, their times averaged")
      ->check(CLI::Range(1, 20));
  app.add_flag("--no-bad-frames", no_bad_frames, "leave the capture with 5 bad frames out");
  app.add_option("--placement-seeds", placement_seeds,
                 "scenes (seeds 1..N) of the placement table, each with independent and smooth arm errors (0: none)");
  app.add_option("--video-frames", video_frames,
                 "frames of the video along the sweep, whose keyframes are refined and the rest followed (0: none)");
  app.add_flag("--no-faults", no_faults, "leave the real rig faults (hand-eye, k3 lens, gripper, backdrop, timestamp) out");
  app.add_option("--gripper-seeds", gripper_seeds,
                 "scenes (seeds 1..N) of the gripper table: each clean, with the rig's true pixels masked, and with the "
                 "gripper in view (0: none)");
  mvf::PoseRefinementOptions options;  // the defaults; one row of the faults table turns the camera mask off
  app.add_option("--sift-max-image-size", options.features.max_image_size,
                 "SIFT downscales larger images to this (features.max_image_size; 0: never)");
  CLI11_PARSE(app, argc, argv);

  const bool colmap = !no_colmap && mvf::ColmapAvailable();
  const std::string stated = "ours (accuracy stated)", estimated = "ours (accuracy estimated)";
  std::vector<std::string> methods = {"kinematic prior (input)", "information limit", stated, estimated};
  if (colmap) methods.push_back("COLMAP 3.8 backend (sequential, overlap 10)");
  std::map<std::string, MethodErrors> results;
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "mvf_pose_benchmark";
  nlohmann::json json;
  // Ours on `scene`, the accuracy stated or estimated, with `with` (the benchmark's options by
  // default) and the capture's `camera_mask` (none by default): its errors and time into `errors`
  // (over `runs` scenes).
  auto run_ours = [&](const mvf::bench::GeneratedScene& scene, bool state_accuracy, MethodErrors* errors, int runs,
                      const mvf::PoseRefinementOptions* with = nullptr, const cv::Mat& camera_mask = cv::Mat()) {
    mvf::Timer timer;
    const mvf::PoseRefinementResult refined =
        mvf::RefinePoses(scene.images, scene.cameras, scene.kinematic,
                         state_accuracy ? scene.capture.pose_accuracy : std::nullopt, with ? *with : options, {},
                         nullptr, camera_mask);
    errors->seconds += timer.ElapsedSeconds() / runs;
    errors->Add(mvf::EvaluateCameraPoses(refined.world_from_camera, scene.truth.world_from_camera));
    errors->prior_rotation_deg.push_back(refined.accuracy.rotation_deg);
    errors->prior_translation_m.push_back(refined.accuracy.translation_m);
    std::fprintf(stderr, "%s\n", refined.BriefReport().c_str());
    return refined;
  };
  for (int seed = 1; seed <= seeds; ++seed) {
    const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(seed, frames, scratch);
    const mvf::GroundTruth& truth = scene.truth;
    results[methods[0]].Add(mvf::EvaluateCameraPoses(scene.kinematic, truth.world_from_camera));
    results[methods[1]].Add(mvf::EvaluateCameraPoses(
        mvf::InformationLimitPoses(truth.world_from_camera, scene.kinematic, mvf::InformationLimitOptions()),
        truth.world_from_camera));
    run_ours(scene, true, &results[stated], seeds);
    run_ours(scene, false, &results[estimated], seeds);
    if (colmap) {
      std::vector<std::string> names;
      for (const mvf::CaptureFrame& frame : scene.capture.frames) names.push_back(frame.image);
      mvf::ColmapBackendOptions colmap_options;
      colmap_options.matcher = mvf::ColmapMatcher::kSequential;  // exhaustive takes ~190 s per scene here, for worse poses
      const mvf::ColmapBackendResult reference =
          mvf::RefinePosesWithColmap(scratch, names, scene.capture.camera, scene.kinematic,
                                     scratch.parent_path() / "mvf_pose_benchmark_colmap", colmap_options);
      results[methods[4]].seconds += reference.seconds / seeds;
      results[methods[4]].Add(mvf::EvaluateCameraPoses(reference.world_from_camera, truth.world_from_camera));
    }
  }
  std::vector<std::string> header = {"method (" + std::to_string(seeds) + " scenes x " + std::to_string(frames) + " frames)"};
  header.insert(header.end(), kErrorColumns.begin(), kErrorColumns.end());
  mvf::TextTable table(header);
  json["results"] = nlohmann::json::array();
  for (const std::string& method : methods) {
    const ErrorRow row = MakeErrorRow(method, results[method]);
    table.AddRow(row.cells);
    json["results"].push_back(row.json);
  }
  std::printf("%s", table.ToString().c_str());
  std::printf("true per-frame accuracy of the generated arm: %.3f deg / %.2f mm per axis\n",
              mvf::PoseNoiseOptions().rotation_sigma_deg, 1000 * mvf::PoseNoiseOptions().translation_sigma_m);

  // 5 bad frames of 60.
  if (!no_bad_frames) {
    mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(1, 60, scratch);
    const mvf::bench::GeneratedScene other = mvf::bench::GenerateScene(101, 60, scratch);
    const std::vector<int> bad = {10, 20, 30, 40, 50};
    scene.images[10].setTo(cv::Scalar(0, 0, 0));
    cv::GaussianBlur(scene.images[20], scene.images[20], cv::Size(), 40);
    scene.images[30] = other.images[30].clone();
    scene.images[40] = scene.images[39].clone();
    scene.kinematic[50].translation += Eigen::Vector3d(0.06, -0.06, 0.05);  // 10 cm
    // The scene without the frames in `dropped`, and the kept frames' indices in `scene`.
    auto without_frames = [&](const std::vector<int>& dropped, std::vector<int>* kept) {
      mvf::bench::GeneratedScene part = scene;
      part.images.clear();
      part.cameras.clear();
      part.kinematic.clear();
      part.truth.world_from_camera.clear();
      for (int f = 0; f < 60; ++f) {
        if (std::find(dropped.begin(), dropped.end(), f) != dropped.end()) continue;
        kept->push_back(f);
        part.images.push_back(scene.images[f]);
        part.cameras.push_back(scene.cameras[f]);
        part.kinematic.push_back(scene.kinematic[f]);
        part.truth.world_from_camera.push_back(scene.truth.world_from_camera[f]);
      }
      return part;
    };
    // The clean run has none of the 5; the second leaves out only the 4 the images cannot place,
    // so frame 50 (corrected, and then information for its neighbours) is in both runs it compares.
    std::vector<int> good_frames, placeable_frames;
    const mvf::bench::GeneratedScene good = without_frames(bad, &good_frames);
    const mvf::bench::GeneratedScene placeable = without_frames({10, 20, 30, 40}, &placeable_frames);
    mvf::TextTable bad_table({"5 bad frames of 60 (10 black, 20 blurred, 30 other scene, 40 = 39's image, 50 pose 10 cm off)",
                              "left out", "resected", "frame 50 error deg / mm", "others vs clean run max deg",
                              "max mm", "vs run without 10-40 max deg", "max mm", "time s"});
    json["bad_frames"] = nlohmann::json::array();
    // The largest difference of `run`'s poses from `reference`'s over the 55 good frames.
    auto max_difference = [&](const mvf::PoseRefinementResult& run, const mvf::PoseRefinementResult& reference,
                              const std::vector<int>& reference_frames) {
      std::pair<double, double> max{0, 0};
      for (std::size_t k = 0; k < reference_frames.size(); ++k) {
        const int f = reference_frames[k];
        if (std::find(bad.begin(), bad.end(), f) != bad.end()) continue;
        max.first = std::max(max.first, mvf::RotationDistanceDeg(run.world_from_camera[f], reference.world_from_camera[k]));
        max.second = std::max(max.second, (run.world_from_camera[f].translation - reference.world_from_camera[k].translation).norm());
      }
      return max;
    };
    for (const bool state : {true, false}) {
      MethodErrors with, without, without_unplaceable;
      const mvf::PoseRefinementResult all = run_ours(scene, state, &with, 1);
      const auto [max_deg, max_m] = max_difference(all, run_ours(good, state, &without, 1), good_frames);
      const auto [placeable_deg, placeable_m] =
          max_difference(all, run_ours(placeable, state, &without_unplaceable, 1), placeable_frames);
      const double frame50_deg = mvf::RotationDistanceDeg(all.world_from_camera[50], scene.truth.world_from_camera[50]);
      const double frame50_m = (all.world_from_camera[50].translation - scene.truth.world_from_camera[50].translation).norm();
      const std::string method = state ? stated : estimated;
      bad_table.AddRow({method, LeftOutList(all, false), LeftOutList(all, true),
                        mvf::FormatFixed(frame50_deg, 3) + " / " + mvf::FormatFixed(1000 * frame50_m, 2),
                        mvf::FormatFixed(max_deg, 4), mvf::FormatFixed(1000 * max_m, 3), mvf::FormatFixed(placeable_deg, 4),
                        mvf::FormatFixed(1000 * placeable_m, 3), mvf::FormatFixed(with.seconds, 2)});
      json["bad_frames"].push_back({{"method", method}, {"left_out", LeftOutList(all, false)},
                                    {"resected", LeftOutList(all, true)}, {"frame50_error_deg", frame50_deg},
                                    {"frame50_error_mm", 1000 * frame50_m}, {"others_max_deg", max_deg},
                                    {"others_max_mm", 1000 * max_m}, {"others_vs_placeable_max_deg", placeable_deg},
                                    {"others_vs_placeable_max_mm", 1000 * placeable_m}, {"time_s", with.seconds}});
      for (std::size_t f = 0; f < all.frames.size(); ++f) {
        std::fprintf(stderr, "frame %zu: %d observations, correction %.3f deg / %.2f mm %s\n", f, all.observations[f],
                     mvf::RotationDistanceDeg(all.world_from_camera[f], scene.kinematic[f]),
                     1000 * (all.world_from_camera[f].translation - scene.kinematic[f].translation).norm(),
                     all.frames[f].note.c_str());
      }
    }
    std::printf("\n%s", bad_table.ToString().c_str());
  }

  // Faults of real rigs, each against the same scene (seed 1) without it: a camera mount 7 cm /
  // 1 deg from its nominal hand-eye calibration, a lens with k3 (a five-coefficient calibration),
  // the gripper's fingers and a cable in view, a backdrop that turns with the camera over a third
  // of the path, a burnt-in clock.
  if (!no_faults) {
    mvf::TextTable fault_table({"real rig faults (seed 1, 60 frames; accuracy stated)", "registered, suspect", "masked %",
                                "rot median deg", "pos median mm", "aligned rot median deg", "aligned pos median mm",
                                "vs clean max deg / mm", "worse than kinematic + 1 sigma (unflagged)", "hand-eye error deg / mm",
                                "vs the limit's deg / mm", "time s"});
    json["faults"] = nlohmann::json::array();
    mvf::SynthOptions clean;
    clean.seed = 1;
    // Each with the camera mask on, but for the rows "camera mask off": the backdrop with it off,
    // where nothing stops the backdrop's features from pulling poses, and the flags are what is left.
    std::vector<std::tuple<std::string, mvf::SynthOptions, bool>> variants = {{"clean (hand-eye 0.5 deg / 5 mm)", clean, true}};
    auto variant = [&](const std::string& name, auto change, bool mask = true) {
      mvf::SynthOptions synth = clean;
      change(synth);
      variants.emplace_back(name, synth, mask);
    };
    variant("camera mount 7 cm / 1 deg off its hand-eye", [](mvf::SynthOptions& o) {
      o.noise.hand_eye_rotation_deg = 1.0;
      o.noise.hand_eye_translation_m = 0.07;
    });
    variant("lens with k3 (k1 -0.21, k2 0.06, k3 -0.015)",
            [](mvf::SynthOptions& o) { o.distortion = {-0.21, 0.06, 0.0004, -0.0003, -0.015}; });
    variant("gripper fingers and a cable in view", [](mvf::SynthOptions& o) { o.rig.gripper = o.rig.cable = true; });
    variant("backdrop turning with the camera, a third of the path", [](mvf::SynthOptions& o) { o.rig.backdrop_share = 1.0 / 3; });
    variant("burnt-in timestamp", [](mvf::SynthOptions& o) { o.rig.timestamp = true; });
    variant("the backdrop, camera mask off", [](mvf::SynthOptions& o) { o.rig.backdrop_share = 1.0 / 3; }, false);
    // A real arm's errors change smoothly along the path (its joints' offsets): neighbours'
    // relative motions are nearly exact, which is what the flags test the corrections against.
    variant("clean, arm errors smooth over 10 frames", [](mvf::SynthOptions& o) { o.noise.smooth_frames = 10; });
    variant("the backdrop, camera mask off, smooth errors", [](mvf::SynthOptions& o) {
      o.rig.backdrop_share = 1.0 / 3;
      o.noise.smooth_frames = 10;
    }, false);
    std::vector<mvf::Rigid3d> clean_poses, timestamp_poses;
    std::optional<mvf::bench::GeneratedScene> clean_scene;  // the first variant's
    cv::Mat timestamp_mask;
    for (const auto& [name, synth, mask] : variants) {
      const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(synth, scratch);
      MethodErrors errors;
      options.camera_mask.enabled = mask;
      const mvf::PoseRefinementResult refined = run_ours(scene, true, &errors, 1);
      options.camera_mask.enabled = true;
      const bool success = refined.status == mvf::PoseRefinementResult::Status::kSuccess;
      if (synth.rig.timestamp) {
        timestamp_poses = refined.world_from_camera;
        timestamp_mask = refined.camera_masks.capture;
      }
      const auto registered = std::count_if(refined.frames.begin(), refined.frames.end(),
                                            [](const mvf::FrameRegistration& f) { return f.registered; });
      // The estimate is kinematic_camera_from_camera, the inverse of the generator's error; what
      // the images and priors determine of it is the information limit's.
      const mvf::Rigid3d truth = scene.truth.true_camera_from_kinematic_camera.value_or(mvf::Rigid3d()).Inverse();
      const double hand_eye_deg = mvf::RotationDistanceDeg(refined.kinematic_camera_from_camera, truth);
      const double hand_eye_m = (refined.kinematic_camera_from_camera.translation - truth.translation).norm();
      mvf::Rigid3d limit;
      mvf::InformationLimitPoses(scene.truth.world_from_camera, scene.kinematic, mvf::InformationLimitOptions(), &limit);
      const double limit_deg = mvf::RotationDistanceDeg(refined.kinematic_camera_from_camera, limit);
      const double limit_m = (refined.kinematic_camera_from_camera.translation - limit.translation).norm();
      // Frames the refinement put farther from the truth than their kinematic poses by more than
      // a sigma of the priors (norm over the axes), and the largest difference from the clean run.
      int worse = 0;
      double vs_clean_deg = 0, vs_clean_m = 0;
      if (clean_poses.empty()) {
        clean_poses = refined.world_from_camera;
        clean_scene = scene;
      }
      for (int f = 0; f < 60; ++f) {
        const mvf::Rigid3d& t = scene.truth.world_from_camera[f];
        const double sigma_deg = std::sqrt(3.0) * refined.accuracy.rotation_deg;
        const double sigma_m = std::sqrt(3.0) * refined.accuracy.translation_m;
        worse += refined.frames[f].suspect.empty() &&
                 (mvf::RotationDistanceDeg(refined.world_from_camera[f], t) >
                      mvf::RotationDistanceDeg(scene.kinematic[f], t) + sigma_deg ||
                  (refined.world_from_camera[f].translation - t.translation).norm() >
                      (scene.kinematic[f].translation - t.translation).norm() + sigma_m);
        vs_clean_deg = std::max(vs_clean_deg, mvf::RotationDistanceDeg(refined.world_from_camera[f], clean_poses[f]));
        vs_clean_m = std::max(vs_clean_m, (refined.world_from_camera[f].translation - clean_poses[f].translation).norm());
      }
      for (int f = 0; f < 60; ++f) {
        if (refined.frames[f].suspect.empty()) continue;
        std::fprintf(stderr, "%s: frame %d, %.3f deg / %.2f mm from the truth (kinematic %.3f / %.2f), suspect: %s\n",
                     name.c_str(), f, mvf::RotationDistanceDeg(refined.world_from_camera[f], scene.truth.world_from_camera[f]),
                     1000 * (refined.world_from_camera[f].translation - scene.truth.world_from_camera[f].translation).norm(),
                     mvf::RotationDistanceDeg(scene.kinematic[f], scene.truth.world_from_camera[f]),
                     1000 * (scene.kinematic[f].translation - scene.truth.world_from_camera[f].translation).norm(),
                     refined.frames[f].suspect.c_str());
      }
      const ErrorRow row = MakeErrorRow(name, errors);
      const auto suspect = std::count_if(refined.frames.begin(), refined.frames.end(),
                                         [](const mvf::FrameRegistration& f) { return !f.suspect.empty(); });
      fault_table.AddRow({name,
                          success ? std::to_string(registered) + "/60, " + std::to_string(suspect) + " suspect" +
                                        (refined.placement_warning.empty() ? "" : ", placement weak")
                                  : "refused: " + refined.status_message,
                          mvf::FormatFixed(100 * refined.rigid_to_camera_share, 1), row.cells[1], row.cells[3],
                          row.cells[5], row.cells[6],
                          mvf::FormatFixed(vs_clean_deg, 4) + " / " + mvf::FormatFixed(1000 * vs_clean_m, 3),
                          std::to_string(worse),
                          mvf::FormatFixed(hand_eye_deg, 3) + " / " + mvf::FormatFixed(1000 * hand_eye_m, 2),
                          mvf::FormatFixed(limit_deg, 3) + " / " + mvf::FormatFixed(1000 * limit_m, 2), row.cells[8]});
      nlohmann::json entry = row.json;
      entry["registered"] = success ? registered : 0;
      entry["suspect"] = suspect;
      entry["placement_weak"] = !refined.placement_warning.empty();
      entry["masked_share"] = refined.rigid_to_camera_share;
      entry["vs_clean_max_deg"] = vs_clean_deg;
      entry["vs_clean_max_mm"] = 1000 * vs_clean_m;
      entry["worse_than_kinematic_by_a_sigma"] = worse;
      entry["hand_eye_error_deg"] = hand_eye_deg;
      entry["hand_eye_error_mm"] = 1000 * hand_eye_m;
      entry["hand_eye_vs_limit_deg"] = limit_deg;
      entry["hand_eye_vs_limit_mm"] = 1000 * limit_m;
      json["faults"].push_back(entry);
    }
    std::printf("\n%s", fault_table.ToString().c_str());
    // The clock's pixels hold no scene: the clean scene with what the timestamp run masked given
    // as its camera.mask tells what the clock itself leaves in the poses from what leaving its
    // pixels out does.
    if (!timestamp_mask.empty()) {
      const mvf::bench::GeneratedScene& scene = *clean_scene;
      const mvf::PoseRefinementResult masked = mvf::RefinePoses(scene.images, scene.cameras, scene.kinematic,
                                                                scene.capture.pose_accuracy, options, {}, nullptr, timestamp_mask);
      std::vector<double> degrees, metres;
      for (std::size_t f = 0; f < masked.world_from_camera.size(); ++f) {
        degrees.push_back(mvf::RotationDistanceDeg(masked.world_from_camera[f], timestamp_poses[f]));
        metres.push_back((masked.world_from_camera[f].translation - timestamp_poses[f].translation).norm());
      }
      const mvf::ErrorStats rotation = mvf::ComputeErrorStats(degrees), translation = mvf::ComputeErrorStats(metres);
      std::printf("burnt-in timestamp against the clean scene with the pixels its run masked given as camera.mask: "
                  "median %.4f deg / %.3f mm, max %.4f deg / %.3f mm\n",
                  rotation.median, 1000 * translation.median, rotation.max, 1000 * translation.max);
      json["timestamp_vs_masked_clean"] = {{"median_deg", rotation.median}, {"median_mm", 1000 * translation.median},
                                           {"max_deg", rotation.max}, {"max_mm", 1000 * translation.max}};
    }
  }

  // The gripper over seeds: each scene clean, the same with the rig's true pixels given as its
  // camera.mask (what the occlusion alone costs: the nearest table is hidden), and with the
  // gripper and cable in view, its mask found, and its true pixels given with none found; errors
  // pooled over the scenes.
  if (gripper_seeds > 0) {
    const std::vector<std::string> rows = {"clean", "clean, the rig's true pixels masked (camera.mask)",
                                           "gripper and cable in view, mask found",
                                           "gripper and cable in view, its true pixels given as camera.mask, none found"};
    std::vector<MethodErrors> pooled(rows.size());
    std::vector<double> found_share, true_share;
    for (int seed = 1; seed <= gripper_seeds; ++seed) {
      mvf::SynthOptions synth;
      synth.seed = seed;
      synth.rig.gripper = synth.rig.cable = true;
      const mvf::bench::GeneratedScene gripper = mvf::bench::GenerateScene(synth, scratch);
      const cv::Mat rig = mvf::ReadGreyImage(scratch / "truth/rig_mask.png");
      const mvf::PoseRefinementResult found = run_ours(gripper, true, &pooled[2], gripper_seeds);
      found_share.push_back(found.rigid_to_camera_share);
      true_share.push_back(cv::countNonZero(rig) / static_cast<double>(rig.total()));
      const cv::Mat scene_pixels = rig == 0;
      mvf::PoseRefinementOptions true_mask_only = options;
      true_mask_only.camera_mask.enabled = false;
      run_ours(gripper, true, &pooled[3], gripper_seeds, &true_mask_only, scene_pixels);
      synth.rig.gripper = synth.rig.cable = false;
      const mvf::bench::GeneratedScene clean = mvf::bench::GenerateScene(synth, scratch);
      run_ours(clean, true, &pooled[0], gripper_seeds);
      run_ours(clean, true, &pooled[1], gripper_seeds, nullptr, scene_pixels);
    }
    std::vector<std::string> header = {"gripper (seeds 1.." + std::to_string(gripper_seeds) + ", accuracy stated)"};
    header.insert(header.end(), kErrorColumns.begin(), kErrorColumns.end());
    mvf::TextTable gripper_table(header);
    json["gripper"] = nlohmann::json::array();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      ErrorRow row = MakeErrorRow(rows[k], pooled[k]);
      gripper_table.AddRow(row.cells);
      json["gripper"].push_back(row.json);
    }
    std::printf("\n%smasked: %.1f%% found, the rig's true pixels %.1f%% (means over the scenes)\n",
                gripper_table.ToString().c_str(), 100 * Mean(found_share), 100 * Mean(true_share));
    json["gripper_masked_share"] = {{"found", Mean(found_share)}, {"true", Mean(true_share)}};
  }

  // Evidence of placement: per scene of seeds 1..placement_seeds, the arm's errors independent
  // and smooth along the path, the refined poses' error in the world frame against the error the
  // run predicts for them (placement_accuracy.h) and the kinematic poses' own; RMS over frames of
  // the error's norm (the prediction: sqrt(3) x its per-axis sigma).
  if (placement_seeds > 0) {
    mvf::TextTable placement_table({"placement in the world frame (60 frames, accuracy stated)", "arm errors",
                                    "kinematic rot RMS deg", "ours", "predicted", "kinematic pos RMS mm", "ours",
                                    "predicted", "correlation", "independent frames", "flagged"});
    json["placement"] = nlohmann::json::array();
    for (int seed = 1; seed <= placement_seeds; ++seed) {
      for (const double smooth : {0.0, 10.0}) {
        mvf::SynthOptions synth;
        synth.seed = seed;
        synth.noise.smooth_frames = smooth;
        const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(synth, scratch);
        MethodErrors errors;
        const mvf::PoseRefinementResult refined = run_ours(scene, true, &errors, 1);
        const mvf::CameraErrors kinematic = mvf::EvaluateCameraPoses(scene.kinematic, scene.truth.world_from_camera);
        const mvf::CameraErrors ours = mvf::EvaluateCameraPoses(refined.world_from_camera, scene.truth.world_from_camera);
        auto rms = [](const std::vector<double>& values) {
          double sum = 0;
          for (const double v : values) sum += v * v;
          return std::sqrt(sum / values.size());
        };
        std::vector<double> predicted_deg, predicted_m;
        for (const mvf::FrameRegistration& frame : refined.frames) {
          if (!frame.placement) continue;
          predicted_deg.push_back(std::sqrt(3.0) * frame.placement->rotation_deg);
          predicted_m.push_back(std::sqrt(3.0) * frame.placement->translation_m);
        }
        const bool has = refined.placement.has_value();
        const std::string name = "seed " + std::to_string(seed);
        const std::string kind = smooth > 0 ? "smooth over 10 frames" : "independent";
        placement_table.AddRow({name, kind, mvf::FormatFixed(rms(kinematic.rotation_deg), 3),
                                mvf::FormatFixed(rms(ours.rotation_deg), 3),
                                has ? mvf::FormatFixed(rms(predicted_deg), 3) : "-",
                                mvf::FormatFixed(1000 * rms(kinematic.translation_m), 2),
                                mvf::FormatFixed(1000 * rms(ours.translation_m), 2),
                                has ? mvf::FormatFixed(1000 * rms(predicted_m), 2) : "-",
                                has ? mvf::FormatFixed(refined.placement->correlation, 3) : "-",
                                has ? mvf::FormatFixed(refined.placement->independent_frames, 1) : "-",
                                refined.placement_warning.empty() ? "no" : "yes"});
        json["placement"].push_back(
            {{"seed", seed}, {"smooth_frames", smooth}, {"kinematic_rotation_rms_deg", rms(kinematic.rotation_deg)},
             {"rotation_rms_deg", rms(ours.rotation_deg)}, {"predicted_rotation_rms_deg", rms(predicted_deg)},
             {"kinematic_position_rms_mm", 1000 * rms(kinematic.translation_m)},
             {"position_rms_mm", 1000 * rms(ours.translation_m)}, {"predicted_position_rms_mm", 1000 * rms(predicted_m)},
             {"correlation", has ? refined.placement->correlation : 0.0},
             {"independent_frames", has ? refined.placement->independent_frames : 0.0},
             {"flagged", !refined.placement_warning.empty()}});
      }
    }
    std::printf("\n%s", placement_table.ToString().c_str());
  }

  // A large capture.
  if (!no_large) {
    std::map<std::string, MethodErrors> large;
    for (int seed = 1; seed <= large_seeds; ++seed) {
      mvf::SynthOptions synth;
      synth.seed = seed;
      synth.num_frames = 120;
      synth.width = 1280;
      synth.height = 720;
      const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(synth, scratch);
      large["kinematic prior (input)"].Add(mvf::EvaluateCameraPoses(scene.kinematic, scene.truth.world_from_camera));
      run_ours(scene, true, &large[stated], large_seeds);
      run_ours(scene, false, &large[estimated], large_seeds);
    }
    std::vector<std::string> large_header = {"1280x720, 120 frames" +
                                             (large_seeds > 1 ? ", " + std::to_string(large_seeds) + " seeds" : std::string())};
    large_header.insert(large_header.end(), kErrorColumns.begin(), kErrorColumns.end());
    mvf::TextTable large_table(large_header);
    json["large"] = nlohmann::json::array();
    for (const std::string& method : {std::string("kinematic prior (input)"), stated, estimated}) {
      const ErrorRow row = MakeErrorRow(method, large[method]);
      large_table.AddRow(row.cells);
      json["large"].push_back(row.json);
    }
    std::printf("\n%s", large_table.ToString().c_str());
  }
  // A video along the sweep: its keyframes refined, the frames between followed from them
  // (recon/scan_keyframes.h), against the keyframes alone as a capture (the time a video should
  // cost) and the arm. At video rate the arm's errors and the look-at jitter are smooth.
  if (video_frames > 0) {
    mvf::SynthOptions synth;
    synth.num_frames = video_frames;
    synth.noise.smooth_frames = 50;
    synth.path.look_at_smooth_frames = 50;
    const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(synth, scratch);
    const std::unique_ptr<mvf::PoseRefiner> refiner =
        mvf::PoseRefinerRegistry::Choice(mvf::PoseRefiners(), "mvfusion").Make();
    const mvf::SiftRequest request = *mvf::PoseRefinerImageSift(mvf::BackendChoice(mvf::PoseRefiners(), "mvfusion"));
    mvf::Timer timer;
    const mvf::SharedSift sift(scene.images, request);
    const mvf::RefinedPoses video = mvf::RefineScanKeyframes(
        *refiner, {scene.capture, scene.images, &sift, scratch / "work", nullptr, {}}, mvf::ScanKeyframeOptions());
    const double video_s = timer.ElapsedSeconds();
    std::fprintf(stderr, "%s\n", video.summary.c_str());
    // The keyframes alone, as a capture of their own.
    std::vector<int> keyframes;
    int tracked = 0;
    for (std::size_t f = 0; f < video.frames.size(); ++f) {
      if (video.frames[f].keyframe) keyframes.push_back(static_cast<int>(f));
      tracked += video.frames[f].note.rfind("tracked from", 0) == 0;
    }
    const mvf::CaptureSubset keyframe_capture = mvf::KeepFrames(scene.capture, scene.images, keyframes);
    timer.Restart();
    const mvf::SharedSift keyframe_sift(keyframe_capture.images, request);
    const mvf::RefinedPoses alone = refiner->Refine(
        {keyframe_capture.capture, keyframe_capture.images, &keyframe_sift, scratch / "work", nullptr, {}});
    const double alone_s = timer.ElapsedSeconds();
    // Median errors of `poses` (every frame's) over the keyframes and over the others.
    const auto medians = [&](const std::vector<mvf::Rigid3d>& poses, bool of_keyframes) {
      std::vector<mvf::Rigid3d> chosen, truth;
      for (std::size_t f = 0; f < poses.size(); ++f) {
        if (video.frames[f].keyframe != of_keyframes) continue;
        chosen.push_back(poses[f]);
        truth.push_back(scene.truth.world_from_camera[f]);
      }
      const mvf::CameraErrors errors = mvf::EvaluateCameraPoses(chosen, truth);
      return std::pair(mvf::ComputeErrorStats(errors.rotation_deg).median,
                       1000 * mvf::ComputeErrorStats(errors.translation_m).median);
    };
    std::vector<mvf::Rigid3d> alone_poses = scene.kinematic;  // the keyframes', at their frames
    for (std::size_t k = 0; k < keyframes.size(); ++k) alone_poses[keyframes[k]] = alone.world_from_camera[k];
    mvf::TextTable video_table({"video along the sweep: " + std::to_string(video_frames) + " frames, arm errors and look-at smooth over 50 (accuracy stated)",
                                "keyframes", "followed (tracked)", "keyframes rot median deg", "pos median mm",
                                "the others rot median deg", "pos median mm", "time s"});
    json["video"] = nlohmann::json::array();
    const auto add_row = [&](const std::string& method, const std::vector<mvf::Rigid3d>& poses, bool others,
                             const std::string& followed, double seconds) {
      const auto [key_rotation, key_position] = medians(poses, true);
      std::vector<std::string> cells = {method, std::to_string(keyframes.size()), followed,
                                        mvf::FormatFixed(key_rotation, 3), mvf::FormatFixed(key_position, 2)};
      nlohmann::json row = {{"method", method}, {"keyframes", keyframes.size()}, {"tracked", tracked},
                            {"keyframe_rotation_median_deg", key_rotation}, {"keyframe_translation_median_mm", key_position},
                            {"time_s", seconds}};
      if (others) {
        const auto [rotation, position] = medians(poses, false);
        cells.push_back(mvf::FormatFixed(rotation, 3));
        cells.push_back(mvf::FormatFixed(position, 2));
        row["other_rotation_median_deg"] = rotation;
        row["other_translation_median_mm"] = position;
      } else {
        cells.insert(cells.end(), {"-", "-"});
      }
      cells.push_back(mvf::FormatFixed(seconds, 2));
      video_table.AddRow(cells);
      json["video"].push_back(row);
    };
    const std::string followed = std::to_string(video_frames - keyframes.size()) + " (" + std::to_string(tracked) + ")";
    add_row("kinematic prior (input)", scene.kinematic, true, "-", 0);
    add_row("ours: keyframes refined, the others followed", video.world_from_camera, true, followed, video_s);
    add_row("ours on the keyframes alone", alone_poses, false, "-", alone_s);
    std::printf("\n%s", video_table.ToString().c_str());
  }
  std::filesystem::remove_all(scratch);
  std::filesystem::remove_all(scratch.parent_path() / "mvf_pose_benchmark_colmap");

  // Real photographs: Middlebury rings with perturbed true cameras.
  json["middlebury"] = nlohmann::json::array();
  if (std::filesystem::is_directory(middlebury)) {
    mvf::TextTable ring_table({"Middlebury ring (true cameras perturbed per axis, + hand-eye of the same size; errors over the registered frames)", "frames",
                               "registered", "aligned rot median deg", "aligned rot max", "aligned pos median mm",
                               "aligned pos max", "priors deg / mm", "time s"});
    std::vector<std::filesystem::path> folders;
    for (const auto& entry : std::filesystem::directory_iterator(middlebury)) {
      if (entry.is_directory()) folders.push_back(entry.path());
    }
    std::sort(folders.begin(), folders.end());
    for (const std::filesystem::path& folder : folders) {
      const Ring ring = ReadMiddleburyRing(folder);
      // Scale 0: the true cameras themselves, refined under priors too loose to hold them (5 deg /
      // 50 mm): how far the images' own optimum lies from Middlebury's cameras, for ours and for
      // COLMAP's recipe. Then the two perturbations.
      for (const double scale : {0.0, 1.0, 2.0}) {
        mvf::PoseNoiseOptions noise;
        noise.rotation_sigma_deg = 0.5 * scale;
        noise.translation_sigma_m = 0.005 * scale;
        noise.hand_eye_rotation_deg = 0.5 * scale;
        noise.hand_eye_translation_m = 0.005 * scale;
        mvf::Rng rng(7);
        const mvf::NoisyPoses noisy = mvf::ApplyKinematicNoise(ring.truth, noise, rng);
        const std::string perturbation = scale == 0 ? std::string("true cameras")
                                                    : mvf::FormatFixed(noise.rotation_sigma_deg, 1) + " deg / " +
                                                          mvf::FormatFixed(1000 * noise.translation_sigma_m, 0) + " mm";
        // Errors over the frames in `used` (all when empty): a left-out frame keeps its
        // kinematic pose, flagged as unusable.
        auto add = [&](const std::string& method, const std::vector<mvf::Rigid3d>& poses, const std::string& registered,
                       const std::string& priors, double seconds, const std::vector<bool>& used = {}) {
          std::vector<mvf::Rigid3d> estimated, truth;
          for (std::size_t f = 0; f < poses.size(); ++f) {
            if (!used.empty() && !used[f]) continue;
            estimated.push_back(poses[f]);
            truth.push_back(ring.truth[f]);
          }
          const mvf::CameraErrors errors = mvf::EvaluateCameraPoses(estimated, truth);
          const mvf::ErrorStats r = mvf::ComputeErrorStats(errors.aligned_rotation_deg);
          const mvf::ErrorStats t = mvf::ComputeErrorStats(errors.aligned_translation_m);
          const std::string name = ring.name + " " + perturbation + ": " + method;
          ring_table.AddRow({name, std::to_string(ring.images.size()), registered, mvf::FormatFixed(r.median, 3),
                             mvf::FormatFixed(r.max, 3), mvf::FormatFixed(1000 * t.median, 2),
                             mvf::FormatFixed(1000 * t.max, 2), priors, mvf::FormatFixed(seconds, 2)});
          json["middlebury"].push_back({{"ring", ring.name}, {"perturbation", perturbation}, {"method", method},
                                        {"registered", registered}, {"aligned_rotation_deg_median", r.median},
                                        {"aligned_rotation_deg_max", r.max}, {"aligned_position_mm_median", 1000 * t.median},
                                        {"aligned_position_mm_max", 1000 * t.max}, {"time_s", seconds}});
        };
        if (scale > 0) add("perturbed input", noisy.kinematic_world_from_camera, "-", "-", 0);
        const std::vector<std::optional<mvf::PoseAccuracy>> priors =
            scale == 0 ? std::vector<std::optional<mvf::PoseAccuracy>>{mvf::PoseAccuracy{5, 0.05}}
                       : std::vector<std::optional<mvf::PoseAccuracy>>{
                             mvf::PoseAccuracy{noise.rotation_sigma_deg, noise.translation_sigma_m}, std::nullopt};
        for (const std::optional<mvf::PoseAccuracy>& accuracy : priors) {
          mvf::PoseRefinementOptions ring_options;
          ring_options.pairs.max_view_angle_deg = 60;  // a sparse ring: 22.5 deg between neighbours
          mvf::Timer timer;
          const mvf::PoseRefinementResult refined =
              mvf::RefinePoses(ring.images, ring.cameras, noisy.kinematic_world_from_camera, accuracy, ring_options);
          const double seconds = timer.ElapsedSeconds();
          std::fprintf(stderr, "%s: %s %s\n", ring.name.c_str(), refined.status_message.c_str(), refined.BriefReport().c_str());
          for (std::size_t f = 0; f < refined.frames.size(); ++f) {
            std::fprintf(stderr, "  frame %zu: %d observations, error %.3f deg %s\n", f, refined.observations[f],
                         mvf::RotationDistanceDeg(refined.world_from_camera[f], ring.truth[f]), refined.frames[f].note.c_str());
          }
          std::vector<bool> used;
          for (const mvf::FrameRegistration& frame : refined.frames) used.push_back(frame.registered);
          const bool ok = refined.status == mvf::PoseRefinementResult::Status::kSuccess;
          const std::string method = scale == 0 ? "ours, priors 5 deg / 50 mm (the images' optimum)"
                                     : accuracy ? "ours (accuracy stated)"
                                                : "ours (accuracy estimated)";
          add(method, refined.world_from_camera,
              ok ? std::to_string(std::count(used.begin(), used.end(), true)) : "refused",
              mvf::FormatFixed(refined.accuracy.rotation_deg, 3) + " / " +
                  mvf::FormatFixed(1000 * refined.accuracy.translation_m, 2),
              seconds, used);
        }
        if (colmap) {
          // COLMAP's known-pose recipe (no priors: its bundle adjustment frees every pose). A
          // failure of COLMAP's is a row, not the end of the benchmark, with the input's errors
          // (the poses stay kinematic, as the backend leaves a frame it did not register).
          const std::string method = "COLMAP 3.8 backend (exhaustive)";
          try {
            const mvf::ColmapBackendResult reference = mvf::RefinePosesWithColmap(
                ring.folder, ring.image_names, ring.cameras[0], noisy.kinematic_world_from_camera,
                scratch.parent_path() / "mvf_pose_benchmark_colmap", mvf::ColmapBackendOptions());
            add(method, reference.world_from_camera, std::to_string(reference.num_registered), "-", reference.seconds,
                reference.registered);
          } catch (const std::runtime_error& error) {
            std::fprintf(stderr, "%s: COLMAP failed: %s\n", ring.name.c_str(), error.what());
            add(method, noisy.kinematic_world_from_camera, "failed", "-", 0);
          }
        }
      }
    }
    std::filesystem::remove_all(scratch.parent_path() / "mvf_pose_benchmark_colmap");
    std::printf("\n%s", ring_table.ToString().c_str());
  }
  json["benchmark"] = "pose_refinement";
  json["seeds"] = seeds;
  json["frames"] = frames;
  mvf::WriteJsonAtomically(json_path, json);
  std::printf("json: %s\n", json_path.c_str());
  return 0;
}
