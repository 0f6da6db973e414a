// Generator suite: time and ground-truth accuracy of `mvfusion synth` on the default 60-frame
// 640x480 scene, per rendering configuration and thread count, in one table; writes JSON.
//   build/benchmarks/synth_benchmark [--frames 60] [--seeds 1] [--json out.json]

#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/depth_errors.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/text_table.h"

namespace {

struct Config {
  std::string name;
  int supersampling;
  bool shadows;
  int threads;
};

// Depth-map error of the written ground truth against the analytic primitives, all frames.
mvf::ErrorStats GroundTruthDepthError(const std::filesystem::path& folder) {
  const mvf::Capture capture = mvf::ReadCapture(folder, {.check_images = false});
  const mvf::GroundTruth truth = mvf::ReadGroundTruth(folder / "groundtruth.json", capture.frames.size());
  std::vector<mvf::Primitive> shapes;
  std::vector<int> ids;
  for (const mvf::GroundTruthPrimitive& primitive : truth.primitives) {
    shapes.push_back(primitive.shape);
    ids.push_back(primitive.instance_id);
  }
  std::vector<double> errors;
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const std::string name = std::filesystem::path(capture.frames[i].image).filename().string();
    const cv::Mat depth = cv::imread((folder / "truth/depth" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat instance = cv::imread((folder / "truth/instance" / name).string(), cv::IMREAD_UNCHANGED);
    const mvf::PrimitiveDepthErrors frame =
        mvf::DepthErrorsAgainstPrimitives(depth, instance, capture.camera, truth.world_from_camera[i], shapes, ids, 4);
    errors.insert(errors.end(), frame.errors_m.begin(), frame.errors_m.end());
  }
  return mvf::ComputeErrorStats(errors);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Generator benchmark: time and ground-truth accuracy per configuration.");
  int frames = 60, seeds = 1;
  std::string json_path = "synth_benchmark.json";
  app.add_option("--frames", frames, "frames per capture");
  app.add_option("--seeds", seeds, "scenes per configuration (seeds 1..N)");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);

  const std::vector<Config> configs = {
      {"1 ray/px, no shadows", 1, false, 0},
      {"1 ray/px, shadows", 1, true, 0},
      {"default: edge AA 2x2, shadows", 2, true, 0},
      {"edge AA 3x3, shadows", 3, true, 0},
      {"default, 1 thread", 2, true, 1},
  };
  const int cores = tbb::this_task_arena::max_concurrency();
  mvf::TextTable table({"configuration", "threads", "frames", "total s", "s/frame", "render s",
                        "GT depth err mean mm", "max mm", "<= 20 s"});
  nlohmann::json results = nlohmann::json::array();
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "mvf_synth_benchmark";
  for (const Config& config : configs) {
    const int threads = config.threads > 0 ? config.threads : cores;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    double total = 0, render = 0;
    std::vector<double> depth_means, depth_maxes;
    for (int seed = 1; seed <= seeds; ++seed) {
      mvf::SynthOptions options;
      options.seed = seed;
      options.num_frames = frames;
      options.supersampling = config.supersampling;
      options.shadows = config.shadows;
      const mvf::SynthResult result = mvf::Synthesize(options, scratch, /*overwrite=*/true);
      total += result.total_s;
      render += result.render_s;
      const mvf::ErrorStats depth = GroundTruthDepthError(scratch);
      depth_means.push_back(depth.mean);
      depth_maxes.push_back(depth.max);
    }
    total /= seeds;
    render /= seeds;
    const double depth_mean = mvf::ComputeErrorStats(depth_means).mean;
    const double depth_max = mvf::ComputeErrorStats(depth_maxes).max;
    table.AddRow({config.name, std::to_string(threads), std::to_string(frames), mvf::FormatFixed(total, 2),
                  mvf::FormatFixed(total / frames, 3), mvf::FormatFixed(render, 2),
                  mvf::FormatFixed(1000 * depth_mean, 3), mvf::FormatFixed(1000 * depth_max, 3),
                  total <= 20 * frames / 60.0 ? "yes" : "no"});
    results.push_back({{"configuration", config.name}, {"supersampling", config.supersampling},
                       {"shadows", config.shadows}, {"threads", threads}, {"frames", frames},
                       {"seeds", seeds}, {"total_s", total}, {"render_s", render},
                       {"gt_depth_error_mean_mm", 1000 * depth_mean}, {"gt_depth_error_max_mm", 1000 * depth_max}});
  }
  std::filesystem::remove_all(scratch);
  std::printf("%s", table.ToString().c_str());
  mvf::WriteJsonAtomically(json_path, {{"benchmark", "synth"}, {"width", 640}, {"height", 480}, {"results", results}});
  std::printf("json: %s\n", json_path.c_str());
  return 0;
}
