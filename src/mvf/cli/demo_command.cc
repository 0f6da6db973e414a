#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/cli/progress_display.h"
#include "mvf/io/json_fields.h"
#include "mvf/scene/pipeline.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/timer.h"

namespace mvf::cli {

int DemoCommand(int argc, char** argv) {
  CLI::App app("Generate the default scene, run the pipeline on it and evaluate the result.", "mvfusion demo");
  std::string folder = "demo_out";
  SynthOptions options;
  PipelineOptions run_options;
  // --config FILE: {"synth": the generator's options (as `synth --config`), "run": the
  // pipeline's (as `run --config`)}, both optional; flags override the file.
  if (const std::optional<nlohmann::json> config = PreloadConfig(argc, argv)) {
    RejectUnknownKeys(*config, {{"synth", nlohmann::json::object()}, {"run", nlohmann::json::object()}}, "--config");
    if (config->contains("synth")) options = SynthOptionsFromJson(config->at("synth"), "--config: synth");
    if (config->contains("run")) run_options = PipelineOptionsFromJson(config->at("run"), "--config: run");
  }
  app.add_option("-o,--out", folder, "folder for the capture and the outputs (replaced)");
  AddSynthFlags(app, options);
  CommonFlags common;
  common.Add(app);
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("options: synth." + why);
  if (!run_options.Check(&why)) throw std::invalid_argument("options: run." + why);
  common.ApplyThreads();
  const std::filesystem::path root(folder);
  const std::filesystem::path capture = root / "capture", out = root / "output";
  ProgressDisplay display;
  const Timer timer;
  const SynthResult synth = Synthesize(options, capture, /*overwrite=*/true, std::ref(display));
  std::printf("synth: %s\n", synth.BriefReport().c_str());
  const PipelineResult run = RunPipeline(capture, out, run_options, std::ref(display));
  std::printf("run: %s\n\n", run.BriefReport().c_str());
  EvaluateOutput(capture, out);
  std::printf("\ndemo finished in %.1f s\ncapture:     %s\nscene model: %s\nevaluation:  %s\nreport:      %s\n"
              "viewer:      %s\n",
              timer.ElapsedSeconds(), capture.c_str(), (out / "scene_model.json").c_str(), (out / "eval.json").c_str(),
              (out / "report.html").c_str(), std::filesystem::absolute(out / "index.html").c_str());
  return 0;
}

}  // namespace mvf::cli
