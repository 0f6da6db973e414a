// The commands of the `mvfusion` binary; each parses its own arguments (argv[0] is the
// command name) and returns the process exit code. Errors are thrown and reported by main.
#pragma once

#include <filesystem>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mvf/synth/synthesize.h"

namespace mvf::cli {

int SynthCommand(int argc, char** argv);
int RunCommand(int argc, char** argv);
int EvalCommand(int argc, char** argv);
int DemoCommand(int argc, char** argv);
int ImportColmapCommand(int argc, char** argv);
int ExportColmapCommand(int argc, char** argv);
int ImportRos2Command(int argc, char** argv);
int ImportRos1Command(int argc, char** argv);
int ImportTransformsCommand(int argc, char** argv);
int ImportTumCommand(int argc, char** argv);
int ImportBopCommand(int argc, char** argv);
int ExportMcapCommand(int argc, char** argv);
int ExportBopCommand(int argc, char** argv);
int OptionsCommand(int argc, char** argv);

// Shared by `synth` and `demo`: the flags of SynthOptions.
void AddSynthFlags(CLI::App& app, SynthOptions& options);
// Shared by `eval` and `demo`: evaluates `out`/scene_model.json against the capture's ground
// truth (report/evaluation.h), prints the tables, writes `out`/eval.json and rewrites
// `out`/report.html (with the evaluation) and `out`/index.html (with the true solids).
void EvaluateOutput(const std::filesystem::path& capture_folder, const std::filesystem::path& out);

}  // namespace mvf::cli
