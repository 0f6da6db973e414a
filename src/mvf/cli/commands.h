// The commands of the `mvfusion` binary; each parses its own arguments (argv[0] is the
// command name) and returns the process exit code. Errors are thrown and reported by main.
#pragma once

namespace mvf::cli {

int SynthCommand(int argc, char** argv);
int RunCommand(int argc, char** argv);
int EvalCommand(int argc, char** argv);
int DemoCommand(int argc, char** argv);
int ImportColmapCommand(int argc, char** argv);
int ExportColmapCommand(int argc, char** argv);

}  // namespace mvf::cli
