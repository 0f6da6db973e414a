#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/scene/pipeline_options.h"

namespace mvf::cli {

int OptionsCommand(int argc, char** argv) {
  CLI::App app("Print every option with its default, as the JSON that --config reads.", "mvfusion options");
  bool synth = false;
  app.add_flag("--synth", synth, "the generator's options (synth --config) instead of the run's (run --config)");
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  SynthOptions synth_options;
  synth_options.models.emplace_back();  // shows the fields of an extra model
  const nlohmann::json json = synth ? SynthOptionsToJson(synth_options) : PipelineOptionsToJson(PipelineOptions());
  std::printf("%s\n", json.dump(2).c_str());
  return 0;
}

}  // namespace mvf::cli
