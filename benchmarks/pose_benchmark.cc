// Level 1 pose refinement suite: generated 60-frame 640x480 scenes with the default kinematic
// noise; per method, camera errors (absolute and after a similarity alignment) and time, in one
// table; writes JSON. The information limit (true relative geometry placed by the priors) is
// the floor no method beats on average.
// Then, when ../shared/data/middlebury is present (real photos with true cameras), the same
// refinement on each Middlebury ring with perturbed cameras (0.5 deg and 5 mm per frame plus a
// constant 0.5 deg / 5 mm hand-eye error).
//   build/benchmarks/pose_benchmark [--seeds 3] [--frames 60] [--middlebury DIR] [--json out.json]

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "generated_scene.h"
#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/synth/pose_noise.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

struct MethodErrors {
  std::vector<double> rotation_deg, translation_m, aligned_rotation_deg, aligned_translation_m;
  double seconds = 0;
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
  std::vector<cv::Mat> images;
  std::vector<mvf::Camera> cameras;
  std::vector<mvf::Rigid3d> truth;
};

// A Middlebury "*_par.txt": a count, then per image "name k11..k33 r11..r33 t1 t2 t3" with
// x ~ K (R X + t).
Ring ReadMiddleburyRing(const std::filesystem::path& folder) {
  Ring ring;
  ring.name = folder.filename().string();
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Pose refinement benchmark.");
  int seeds = 3, frames = 60;
  std::string middlebury = "../shared/data/middlebury";
  std::string json_path = "pose_benchmark.json";
  app.add_option("--seeds", seeds, "scenes (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  app.add_option("--json", json_path, "where to write the results");
  app.add_option("--middlebury", middlebury, "folder of Middlebury rings (skipped when absent)");
  CLI11_PARSE(app, argc, argv);

  const bool colmap = mvf::ColmapAvailable();
  std::vector<std::string> methods = {"kinematic prior (input)", "information limit", "ours (pose refinement)"};
  if (colmap) methods.push_back("COLMAP 3.8 backend (sequential, overlap 10)");
  std::map<std::string, MethodErrors> results;
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "mvf_pose_benchmark";
  for (int seed = 1; seed <= seeds; ++seed) {
    const mvf::bench::GeneratedScene scene = mvf::bench::GenerateScene(seed, frames, scratch);
    const mvf::Capture& capture = scene.capture;
    const mvf::GroundTruth& truth = scene.truth;
    const std::vector<cv::Mat>& images = scene.images;
    const std::vector<mvf::Camera>& cameras = scene.cameras;
    const std::vector<mvf::Rigid3d>& kinematic = scene.kinematic;
    results[methods[0]].Add(mvf::EvaluateCameraPoses(kinematic, truth.world_from_camera));
    mvf::Timer timer;
    results[methods[1]].Add(mvf::EvaluateCameraPoses(
        mvf::InformationLimitPoses(truth.world_from_camera, kinematic, mvf::InformationLimitOptions()),
        truth.world_from_camera));
    timer.Restart();
    const mvf::PoseRefinementResult refined = mvf::RefinePoses(images, cameras, kinematic, mvf::PoseRefinementOptions());
    results[methods[2]].seconds += timer.ElapsedSeconds() / seeds;
    results[methods[2]].Add(mvf::EvaluateCameraPoses(refined.world_from_camera, truth.world_from_camera));
    if (colmap) {
      std::vector<std::string> names;
      for (const mvf::CaptureFrame& frame : capture.frames) names.push_back(frame.image);
      mvf::ColmapBackendOptions colmap_options;
      colmap_options.matcher = mvf::ColmapMatcher::kSequential;  // exhaustive takes ~190 s per scene here, for worse poses
      const mvf::ColmapBackendResult reference = mvf::RefinePosesWithColmap(
          scratch, names, capture.camera, kinematic, scratch.parent_path() / "mvf_pose_benchmark_colmap", colmap_options);
      results[methods[3]].seconds += reference.seconds / seeds;
      results[methods[3]].Add(mvf::EvaluateCameraPoses(reference.world_from_camera, truth.world_from_camera));
    }
  }
  std::filesystem::remove_all(scratch);
  std::filesystem::remove_all(scratch.parent_path() / "mvf_pose_benchmark_colmap");

  mvf::TextTable table({"method (" + std::to_string(seeds) + " scenes x " + std::to_string(frames) + " frames)",
                        "rot median deg", "rot p90", "pos median mm", "pos p90", "aligned rot median deg",
                        "aligned pos median mm", "time s"});
  nlohmann::json json = nlohmann::json::array();
  for (const std::string& method : methods) {
    const MethodErrors& e = results[method];
    const mvf::ErrorStats r = mvf::ComputeErrorStats(e.rotation_deg), t = mvf::ComputeErrorStats(e.translation_m);
    const mvf::ErrorStats ar = mvf::ComputeErrorStats(e.aligned_rotation_deg);
    const mvf::ErrorStats at = mvf::ComputeErrorStats(e.aligned_translation_m);
    table.AddRow({method, mvf::FormatFixed(r.median, 3), mvf::FormatFixed(r.p90, 3), mvf::FormatFixed(1000 * t.median, 2),
                  mvf::FormatFixed(1000 * t.p90, 2), mvf::FormatFixed(ar.median, 3), mvf::FormatFixed(1000 * at.median, 2),
                  mvf::FormatFixed(e.seconds, 2)});
    json.push_back({{"method", method}, {"rotation_deg_median", r.median}, {"rotation_deg_p90", r.p90},
                    {"position_mm_median", 1000 * t.median}, {"position_mm_p90", 1000 * t.p90},
                    {"aligned_rotation_deg_median", ar.median}, {"aligned_position_mm_median", 1000 * at.median},
                    {"time_s", e.seconds}});
  }
  std::printf("%s", table.ToString().c_str());

  // Real photographs: Middlebury rings with perturbed true cameras.
  nlohmann::json ring_json = nlohmann::json::array();
  if (std::filesystem::is_directory(middlebury)) {
    mvf::TextTable ring_table({"Middlebury ring (perturbed 0.5 deg, 5 mm + hand-eye)", "frames", "aligned rot median deg",
                               "aligned rot max", "aligned pos median mm", "aligned pos max", "time s"});
    std::vector<std::filesystem::path> folders;
    for (const auto& entry : std::filesystem::directory_iterator(middlebury)) {
      if (entry.is_directory()) folders.push_back(entry.path());
    }
    std::sort(folders.begin(), folders.end());
    for (const std::filesystem::path& folder : folders) {
      const Ring ring = ReadMiddleburyRing(folder);
      mvf::PoseNoiseOptions noise;
      noise.rotation_sigma_deg = 0.5 / std::sqrt(3.0);  // 0.5 deg and 5 mm in all, per frame
      noise.translation_sigma_m = 0.005 / std::sqrt(3.0);
      noise.hand_eye_rotation_deg = 0.5;
      noise.hand_eye_translation_m = 0.005;
      mvf::Rng rng(7);
      const mvf::NoisyPoses noisy = mvf::ApplyKinematicNoise(ring.truth, noise, rng);
      mvf::PoseRefinementOptions options;
      options.bundle_adjustment.prior_rotation_sigma_deg = noise.rotation_sigma_deg;
      options.bundle_adjustment.prior_translation_sigma_m = noise.translation_sigma_m;
      options.matching.epipolar_band_px = 60;  // f = 1520 px: 1.2 deg of pose error is ~30 px
      options.triangulation.max_reprojection_px = 60;
      options.pairs.max_view_angle_deg = 60;  // a sparse ring: 22.5 deg between neighbours
      auto add = [&](const std::string& method, const std::vector<mvf::Rigid3d>& poses, double seconds) {
        const mvf::CameraErrors errors = mvf::EvaluateCameraPoses(poses, ring.truth);
        const mvf::ErrorStats r = mvf::ComputeErrorStats(errors.aligned_rotation_deg);
        const mvf::ErrorStats t = mvf::ComputeErrorStats(errors.aligned_translation_m);
        ring_table.AddRow({ring.name + ": " + method, std::to_string(ring.images.size()), mvf::FormatFixed(r.median, 3),
                           mvf::FormatFixed(r.max, 3), mvf::FormatFixed(1000 * t.median, 2), mvf::FormatFixed(1000 * t.max, 2),
                           mvf::FormatFixed(seconds, 2)});
        ring_json.push_back({{"ring", ring.name}, {"method", method}, {"aligned_rotation_deg_median", r.median},
                             {"aligned_rotation_deg_max", r.max}, {"aligned_position_mm_median", 1000 * t.median},
                             {"aligned_position_mm_max", 1000 * t.max}, {"time_s", seconds}});
      };
      add("perturbed input", noisy.kinematic_world_from_camera, 0);
      mvf::Timer timer;
      const mvf::PoseRefinementResult refined =
          mvf::RefinePoses(ring.images, ring.cameras, noisy.kinematic_world_from_camera, options);
      add("ours", refined.world_from_camera, timer.ElapsedSeconds());
    }
    std::printf("\n%s", ring_table.ToString().c_str());
  }
  mvf::WriteJsonAtomically(json_path, {{"benchmark", "pose_refinement"}, {"seeds", seeds}, {"frames", frames},
                                       {"results", json}, {"middlebury", ring_json}});
  std::printf("json: %s\n", json_path.c_str());
  return 0;
}
