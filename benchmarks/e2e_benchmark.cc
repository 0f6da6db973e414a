// End-to-end suite: the whole of `mvfusion run` (Levels 1, 2 and 3 with the integration and every
// output) on generated 640x480 tabletops of about 10 objects (8 unknown, a known box and a known
// can) at several frame counts. Per frame count: wall time per stage and in total, the peak
// resident memory of the run (VmHWM, reset before it), seconds per frame (the growth with the
// frame count), and what the run found: the integrated detection rate (the paper's Table I rule,
// with the primitives and the known objects alone beside it) and the cloud's F-score at 5 mm.
// Writes JSON.
//   build/benchmarks/e2e_benchmark [--frames 60,120] [--seed 1] [--cache DIR] [--json out.json]
// --cache keeps the generated captures in DIR between runs (the pipeline always reruns).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/stage_names.h"
#include "mvf/report/evaluation.h"
#include "mvf/scene/pipeline.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/threads.h"
#include "mvf/util/timer.h"

namespace {

// The kernel's peak resident set of this process, reset by ResetPeakMemory (Linux >= 4.0).
void ResetPeakMemory() { std::ofstream("/proc/self/clear_refs") << "5"; }

double PeakMemoryGiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);  // kB
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("End-to-end benchmark of mvfusion run.");
  std::vector<int> frame_counts = {60, 120};
  std::uint64_t seed = 1;
  std::string json_path = "e2e_benchmark.json", cache;
  app.add_option("--frames", frame_counts, "frame counts")->delimiter(',');
  app.add_option("--seed", seed, "scene seed");
  app.add_option("--cache", cache, "folder that keeps the generated captures between runs");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);
  const std::filesystem::path scratch =
      cache.empty() ? std::filesystem::temp_directory_path() / "mvf_e2e_benchmark" : std::filesystem::path(cache);

  using namespace mvf::stage_names;
  const std::vector<std::string> stages = {kValidate,        kPoseRefinement, kStereo,  kFusion,  kWriteDense,
                                           kDepthRefinement, kSegmentation,   kVoting,  kFitting, kWriteShapes,
                                           kDetection,       kPoseFusion,     kShapeDetection, kWrite};
  std::vector<std::string> header = {"frames"};
  header.insert(header.end(), stages.begin(), stages.end());
  header.insert(header.end(), {"total s", "s/frame", "peak GiB"});
  mvf::TextTable timing(header);
  mvf::TextTable found({"frames", "objects", "primitives alone", "known alone", "integrated", "F-score 5 mm",
                        "cloud points"});
  nlohmann::json json = nlohmann::json::array();
  for (const int frames : frame_counts) {
    const std::filesystem::path folder = scratch / ("frames_" + std::to_string(frames) + "_seed_" + std::to_string(seed));
    const std::filesystem::path capture_folder = folder / "capture", out = folder / "out";
    if (!std::filesystem::exists(capture_folder / "groundtruth.json")) {
      mvf::SynthOptions synth;
      synth.seed = seed;
      synth.num_frames = frames;
      mvf::Synthesize(synth, capture_folder, /*overwrite=*/true);
    }
    std::filesystem::remove_all(out);
    ResetPeakMemory();
    const mvf::Timer timer;
    const mvf::PipelineResult result = mvf::RunPipeline(capture_folder, out, mvf::PipelineOptions());
    const double total = timer.ElapsedSeconds();
    const double peak = PeakMemoryGiB();

    // As `mvfusion eval` scores it (report/evaluation.h).
    const mvf::SceneEvaluation evaluation = mvf::EvaluateScene(mvf::ReadEvaluationInputs(capture_folder, out));
    const mvf::DetectionRates rates = evaluation.detection_rates.value();
    const auto dense = std::find_if(evaluation.clouds.begin(), evaluation.clouds.end(),
                                    [](const mvf::CloudEvaluation& c) { return c.name == "dense cloud (absolute)"; });
    const mvf::FScore fscore = *std::find_if(dense->scores.begin(), dense->scores.end(),
                                             [](const mvf::FScore& f) { return f.threshold_m == 0.005; });

    std::vector<std::string> row = {std::to_string(frames)};
    nlohmann::json entry = {{"frames", frames}, {"seed", seed}};
    for (const std::string& stage : stages) {
      const auto at = result.model.timings_s.find(stage);
      const double seconds = at == result.model.timings_s.end() ? 0.0 : at->second;
      row.push_back(mvf::FormatFixed(seconds, 1));
      entry["stages_s"][stage] = seconds;
    }
    row.insert(row.end(), {mvf::FormatFixed(total, 1), mvf::FormatFixed(total / frames, 2), mvf::FormatFixed(peak, 2)});
    timing.AddRow(row);
    found.AddRow({std::to_string(frames), std::to_string(rates.num_objects),
                  mvf::FormatFixed(rates.primitives_rate, 3), mvf::FormatFixed(rates.known_rate, 3),
                  mvf::FormatFixed(rates.integrated_rate, 3), mvf::FormatFixed(fscore.fscore, 3),
                  std::to_string(result.dense->cloud.points.size())});
    entry.update({{"total_s", total}, {"seconds_per_frame", total / frames}, {"peak_memory_gib", peak},
                  {"objects", rates.num_objects}, {"primitives_rate", rates.primitives_rate},
                  {"known_rate", rates.known_rate}, {"integrated_rate", rates.integrated_rate},
                  {"fscore_5mm", fscore.fscore}, {"cloud_points", result.dense->cloud.points.size()}});
    json.push_back(entry);
    std::printf("%d frames: %.1f s, peak %.2f GiB\n", frames, total, peak);
    std::fflush(stdout);
  }
  std::printf("\nend to end, %d threads (stage seconds; the paper: about 10 minutes for 100 images on a GPU)\n%s",
              mvf::AvailableThreads(), timing.ToString().c_str());
  std::printf("\nwhat the runs found (detection rate by the paper's rule)\n%s", found.ToString().c_str());
  mvf::WriteJsonAtomically(json_path, json);
  std::printf("\nresults: %s\n", json_path.c_str());
  return 0;
}
