#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/report/evaluation.h"

namespace mvf::cli {

void EvaluateOutput(const std::filesystem::path& capture_folder, const std::filesystem::path& out) {
  const EvaluationInputs inputs = ReadEvaluationInputs(capture_folder, out);
  const SceneEvaluation evaluation = EvaluateScene(inputs);
  std::printf("%s", EvaluationTables(evaluation).c_str());
  WriteEvaluation(inputs, evaluation);
}

int EvalCommand(int argc, char** argv) {
  CLI::App app("Compare a scene model with the capture's groundtruth.json.", "mvfusion eval");
  std::string capture, out;
  app.add_option("capture", capture, "capture folder (with scene.json and groundtruth.json)")->required();
  app.add_option("output", out, "output folder of `mvfusion run` (with scene_model.json)")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  EvaluateOutput(capture, out);
  const std::filesystem::path folder(out);
  std::printf("\nevaluation: %s\nreport:     %s\nviewer:     %s\n", (folder / "eval.json").c_str(),
              (folder / "report.html").c_str(), (folder / "index.html").c_str());
  return 0;
}

}  // namespace mvf::cli
