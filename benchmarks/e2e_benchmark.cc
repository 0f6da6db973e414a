// End-to-end and scale suite: the whole of `mvfusion run` (Levels 1, 2 and 3 with the integration
// and every output) on generated tabletops of about 10 objects (8 unknown, a known box and a known
// can) at several frame counts and image sizes. Per capture: wall time per stage and in total; the
// peak resident memory of the run (VmHWM, reset before it once earlier runs' freed memory is
// returned to the kernel) and of each of its progress stages (reset as each begins, the last one
// running to the end; what earlier stages still hold counts); seconds per frame (the growth with
// the frame count); the keyframes; and what the run found: the integrated detection rate (the
// paper's Table I rule, with the primitives and the known objects alone beside it) and the
// cloud's F-score at 5 mm. Captures of at least --video-from frames are one sweep filmed as a
// video: the arm's errors and the look-at jitter change smoothly over 50 frames, as a 30 Hz
// camera's do. --room-frames adds room-size scenes at each size: a walk around the table at
// standing height, turning between the objects and the walls, in a room with 6 cabinets along them
// (synth --path room --cabinets 6). --mesh makes every run's surface mesh too (run --mesh). Writes
// JSON.
//   build/benchmarks/e2e_benchmark [--frames 60,120] [--sizes 640x480,1280x720] [--video-from 500]
//                                  [--room-frames 100] [--seed 1] [--mesh] [--cache DIR] [--json out.json]
// --cache keeps the generated captures in DIR between runs (the pipeline always reruns).

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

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

// Before each run: the memory the last run freed back to the kernel, which KeepFreedMemory
// (util/memory.h) keeps in the process, so that one run's peak does not start at the last one's.
void StartRun() {
  malloc_trim(0);
  ResetPeakMemory();
}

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
  std::vector<std::string> sizes = {"640x480"};
  int video_from = 500;
  std::uint64_t seed = 1;
  std::string json_path = "e2e_benchmark.json", cache;
  app.add_option("--frames", frame_counts, "frame counts")->delimiter(',')->check(CLI::Range(2, 2000));
  app.add_option("--sizes", sizes, "image sizes, WIDTHxHEIGHT")->delimiter(',');
  app.add_option("--video-from", video_from, "captures of at least this many frames are filmed as a video");
  std::vector<int> room_frame_counts;
  app.add_option("--room-frames", room_frame_counts, "frame counts of room-size scenes (none when not given)")
      ->delimiter(',')
      ->check(CLI::Range(2, 2000));
  app.add_option("--seed", seed, "scene seed");
  mvf::PipelineOptions options;
  app.add_flag("--mesh", options.dense.mesh.enabled, "every run also makes the surface mesh (run --mesh)");
  app.add_option("--cache", cache, "folder that keeps the generated captures between runs");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);
  const std::filesystem::path scratch =
      cache.empty() ? std::filesystem::temp_directory_path() / "mvf_e2e_benchmark" : std::filesystem::path(cache);

  using namespace mvf::stage_names;
  const std::vector<std::string> stages = {kValidate,     kPoseRefinement,  kStereo,       kFusion,  kSurfaceMesh,
                                           kWriteDense,   kDepthRefinement, kSegmentation, kVoting,  kFitting,
                                           kWriteShapes,  kDetection,       kPoseFusion,   kShapeDetection, kWrite};
  std::vector<std::string> header = {"size", "frames", "keyframes"};
  header.insert(header.end(), stages.begin(), stages.end());
  header.insert(header.end(), {"total s", "s/frame", "peak GiB"});
  mvf::TextTable timing(header);
  mvf::TextTable found({"size", "frames", "registered", "objects", "primitives alone", "known alone", "integrated",
                        "false pos", "F-score 5 mm", "cloud points", "mesh triangles"});
  // The progress stages' peaks per run; the columns in the order the stages first report.
  std::vector<std::string> progress_stages;
  std::vector<std::pair<std::string, std::map<std::string, double>>> stage_peaks;
  nlohmann::json json = nlohmann::json::array();
  for (const std::string& size : sizes) {
    int width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
      std::fprintf(stderr, "--sizes: %s is not WIDTHxHEIGHT\n", size.c_str());
      return 2;
    }
    std::vector<std::pair<int, bool>> captures;  // frames, room
    for (const int frames : frame_counts) captures.emplace_back(frames, false);
    for (const int frames : room_frame_counts) captures.emplace_back(frames, true);
    for (const auto& [frames, room] : captures) {
      const bool video = !room && frames >= video_from;
      const std::string kind = video ? "video" : room ? "room" : "";
      const std::string frames_name = std::to_string(frames) + (kind.empty() ? "" : " (" + kind + ")");
      const std::string name = size + ", " + frames_name;
      const std::filesystem::path folder = scratch / ("frames_" + std::to_string(frames) + "_" + size +
                                                      (kind.empty() ? "" : "_" + kind) + "_seed_" + std::to_string(seed));
      const std::filesystem::path capture_folder = folder / "capture", out = folder / "out";
      if (!std::filesystem::exists(capture_folder / "groundtruth.json")) {
        mvf::SynthOptions synth;
        synth.seed = seed;
        synth.num_frames = frames;
        synth.width = width;
        synth.height = height;
        if (video) synth.noise.smooth_frames = synth.path.look_at_smooth_frames = 50;
        if (room) {
          synth.path.type = "room";
          synth.path.azimuth_span_deg = 360;
          synth.layout.num_cabinets = 6;
        }
        mvf::Synthesize(synth, capture_folder, /*overwrite=*/true);
      }
      std::filesystem::remove_all(out);
      // As each progress stage begins, the one before gets the peak since it began; the last one
      // runs to the end of the run (the writing of the outputs reports no progress).
      std::map<std::string, double> peaks;
      std::string current;
      double peak = 0;
      auto close_stage = [&] {
        const double stage_peak = PeakMemoryGiB();
        peak = std::max(peak, stage_peak);
        if (!current.empty()) peaks[current] = std::max(peaks[current], stage_peak);
      };
      auto next_stage = [&](const std::string& stage) {
        close_stage();
        if (std::find(progress_stages.begin(), progress_stages.end(), stage) == progress_stages.end()) {
          progress_stages.push_back(stage);
        }
        current = stage;
        ResetPeakMemory();
      };
      std::mutex mutex;
      StartRun();
      const mvf::Timer timer;
      const mvf::PipelineResult result = mvf::RunPipeline(
          capture_folder, out, options, [&](std::string_view stage, std::size_t, std::size_t) {
            const std::lock_guard<std::mutex> lock(mutex);
            if (stage != current) next_stage(std::string(stage));
          });
      const double total = timer.ElapsedSeconds();
      close_stage();
      stage_peaks.emplace_back(name, peaks);
      const std::size_t keyframes =
          std::count_if(result.model.frames.begin(), result.model.frames.end(),
                        [](const mvf::SceneFrame& f) { return f.registration.keyframe; });

      // As `mvfusion eval` scores it (report/evaluation.h).
      const mvf::SceneEvaluation evaluation = mvf::EvaluateScene(mvf::ReadEvaluationInputs(capture_folder, out));
      const mvf::DetectionRates rates = evaluation.detection_rates.value();
      const auto dense =
          std::find_if(evaluation.clouds.begin(), evaluation.clouds.end(),
                       [](const mvf::CloudEvaluation& c) { return c.name == "dense cloud (absolute)"; });
      const mvf::FScore fscore = *std::find_if(dense->scores.begin(), dense->scores.end(),
                                               [](const mvf::FScore& f) { return f.threshold_m == 0.005; });

      std::vector<std::string> row = {size, frames_name, std::to_string(keyframes)};
      nlohmann::json entry = {{"size", size},           {"frames", frames}, {"video", video},
                              {"room", room},           {"keyframes", keyframes}, {"seed", seed}};
      for (const std::string& stage : stages) {
        const auto at = result.model.timings_s.find(stage);
        const double seconds = at == result.model.timings_s.end() ? 0.0 : at->second;
        row.push_back(mvf::FormatFixed(seconds, 1));
        entry["stages_s"][stage] = seconds;
      }
      row.insert(row.end(),
                 {mvf::FormatFixed(total, 1), mvf::FormatFixed(total / frames, 2), mvf::FormatFixed(peak, 2)});
      timing.AddRow(row);
      const std::size_t triangles = result.dense->mesh.mesh.triangles.size();
      const std::size_t registered =
          std::count_if(result.model.frames.begin(), result.model.frames.end(),
                        [](const mvf::SceneFrame& f) { return f.registration.registered; });
      // Solids and known objects matched to nothing true.
      const int false_positives = (evaluation.primitives ? evaluation.primitives->metrics.num_false_positives : 0) +
                                  (evaluation.objects ? evaluation.objects->metrics.num_false_positives : 0);
      found.AddRow({size, frames_name, std::to_string(registered), std::to_string(rates.num_objects),
                    mvf::FormatFixed(rates.primitives_rate, 3), mvf::FormatFixed(rates.known_rate, 3),
                    mvf::FormatFixed(rates.integrated_rate, 3), std::to_string(false_positives),
                    mvf::FormatFixed(fscore.fscore, 3),
                    std::to_string(result.dense->cloud.points.size()), std::to_string(triangles)});
      entry.update({{"total_s", total}, {"seconds_per_frame", total / frames}, {"peak_memory_gib", peak},
                    {"stage_peak_memory_gib", peaks}, {"objects", rates.num_objects},
                    {"primitives_rate", rates.primitives_rate}, {"known_rate", rates.known_rate},
                    {"integrated_rate", rates.integrated_rate}, {"registered", registered},
                    {"false_positives", false_positives}, {"fscore_5mm", fscore.fscore},
                    {"cloud_points", result.dense->cloud.points.size()}, {"mesh_triangles", triangles}});
      json.push_back(entry);
      std::printf("%s: %.1f s, peak %.2f GiB\n", name.c_str(), total, peak);
      std::fflush(stdout);
    }
  }
  std::vector<std::string> memory_header = {"capture"};
  memory_header.insert(memory_header.end(), progress_stages.begin(), progress_stages.end());
  mvf::TextTable memory(memory_header);
  for (const auto& [capture, peaks] : stage_peaks) {
    std::vector<std::string> row = {capture};
    for (const std::string& stage : progress_stages) {
      const auto at = peaks.find(stage);
      row.push_back(at == peaks.end() ? "-" : mvf::FormatFixed(at->second, 2));
    }
    memory.AddRow(row);
  }
  std::printf("\nend to end, %d threads (stage seconds; the paper: about 10 minutes for 100 images on a GPU)\n%s",
              mvf::AvailableThreads(), timing.ToString().c_str());
  std::printf("\npeak memory per progress stage, GiB (what earlier stages still hold counts)\n%s",
              memory.ToString().c_str());
  std::printf("\nwhat the runs found (detection rate by the paper's rule)\n%s", found.ToString().c_str());
  mvf::WriteJsonAtomically(json_path, json);
  std::printf("\nresults: %s\n", json_path.c_str());
  return 0;
}
