// Level 1 pose refinement suite: generated 60-frame 640x480 scenes with the default kinematic
// noise; per method, camera errors (absolute and after a similarity alignment) and time, in one
// table; writes JSON. The information limit (true relative geometry placed by the priors) is
// the floor no method beats on average.
//   build/benchmarks/pose_benchmark [--seeds 3] [--frames 60] [--json out.json]

#include <cstdio>
#include <filesystem>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/information_limit.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/synth/synthesize.h"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Pose refinement benchmark.");
  int seeds = 3, frames = 60;
  std::string json_path = "pose_benchmark.json";
  app.add_option("--seeds", seeds, "scenes (seeds 1..N)");
  app.add_option("--frames", frames, "frames per scene");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);

  const bool colmap = mvf::ColmapAvailable();
  std::vector<std::string> methods = {"kinematic prior (input)", "information limit", "ours (pose refinement)"};
  if (colmap) methods.push_back("COLMAP 3.8 backend (exhaustive)");
  std::map<std::string, MethodErrors> results;
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "mvf_pose_benchmark";
  for (int seed = 1; seed <= seeds; ++seed) {
    mvf::SynthOptions synth;
    synth.seed = seed;
    synth.num_frames = frames;
    mvf::Synthesize(synth, scratch, /*overwrite=*/true);
    const mvf::Capture capture = mvf::ReadCapture(scratch);
    const mvf::GroundTruth truth = mvf::ReadGroundTruth(scratch / "groundtruth.json", capture.frames.size());
    std::vector<cv::Mat> images;
    std::vector<mvf::Camera> cameras;
    std::vector<mvf::Rigid3d> kinematic;
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      images.push_back(mvf::ReadColorImage(capture.ImagePath(i)));
      cameras.push_back(capture.frames[i].camera);
      kinematic.push_back(capture.frames[i].world_from_camera);
    }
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
      const mvf::ColmapBackendResult reference = mvf::RefinePosesWithColmap(
          scratch, names, capture.camera, kinematic, scratch.parent_path() / "mvf_pose_benchmark_colmap",
          mvf::ColmapBackendOptions());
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
  mvf::WriteJsonAtomically(json_path, {{"benchmark", "pose_refinement"}, {"seeds", seeds}, {"frames", frames}, {"results", json}});
  std::printf("json: %s\n", json_path.c_str());
  return 0;
}
