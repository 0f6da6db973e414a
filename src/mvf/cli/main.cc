// mvfusion: multi-level scene understanding of a tabletop from a robot's wrist-camera images.
// One binary with a command table; each command lives in its own file.

#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string_view>

#include <glog/logging.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "mvf/cli/commands.h"
#include "mvf/util/check.h"
#include "mvf/util/memory.h"
#include "mvf/util/version.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*function)(int, char**);
};

constexpr Command kCommands[] = {
    {"synth", "generate a synthetic tabletop capture with ground truth", mvf::cli::SynthCommand},
    {"run", "run the pipeline on a capture, write a scene model", mvf::cli::RunCommand},
    {"eval", "compare a scene model with the capture's ground truth", mvf::cli::EvalCommand},
    {"demo", "synth the default scene, run and evaluate it", mvf::cli::DemoCommand},
    {"import-colmap", "make a capture from a COLMAP text model and its images", mvf::cli::ImportColmapCommand},
    {"import-ros2", "make a capture from a ROS 2 bag (MCAP or sqlite3): images, CameraInfo, TF", mvf::cli::ImportRos2Command},
    {"import-ros1", "make a capture from a ROS 1 bag: images, CameraInfo, TF", mvf::cli::ImportRos1Command},
    {"import-transforms", "make a capture from a nerfstudio / instant-ngp transforms.json", mvf::cli::ImportTransformsCommand},
    {"import-tum", "make a capture from a TUM RGB-D folder (rgb.txt, groundtruth.txt)", mvf::cli::ImportTumCommand},
    {"import-bop", "make a capture from a BOP scene with its models (and ground truth)", mvf::cli::ImportBopCommand},
    {"export-colmap", "write cameras as a COLMAP text model", mvf::cli::ExportColmapCommand},
    {"export-mcap", "write a finished run as a ROS 2 bag (MCAP) for Foxglove, Rerun, ros2 bag play", mvf::cli::ExportMcapCommand},
    {"export-bop", "write a capture as a BOP scene and a run's object poses as BOP results", mvf::cli::ExportBopCommand},
    {"options", "print every option with its default (the JSON --config reads)", mvf::cli::OptionsCommand},
};

void PrintHelp() {
  std::printf("mvfusion %s: multi-level tabletop scene understanding from wrist-camera images\n\n"
              "Usage: mvfusion <command> [options]   (mvfusion <command> --help for its options)\n\n"
              "commands:\n", std::string(mvf::ProgramVersion()).c_str());
  for (const Command& command : kCommands) std::printf("  %-19s %s\n", command.name, command.summary);
  std::printf("  %-19s %s\n  %-19s %s\n", "help", "show this list", "--version", "print the version");
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  spdlog::set_default_logger(spdlog::stderr_color_mt("mvfusion"));
  spdlog::set_pattern("[%l] %v");
  // Ceres logs through glog; its warnings (a solve that ended early, which our code handles and
  // reports in its own words) are for Ceres's developers, not a user's terminal.
  FLAGS_minloglevel = google::GLOG_ERROR;
  if (argc < 2 || std::strcmp(argv[1], "help") == 0 || std::strcmp(argv[1], "--help") == 0 ||
      std::strcmp(argv[1], "-h") == 0) {
    PrintHelp();
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("mvfusion %s (build %s)\n", std::string(mvf::ProgramVersion()).c_str(), std::string(mvf::BuildId()).c_str());
    return 0;
  }
  for (const Command& command : kCommands) {
    if (std::string_view(argv[1]) != command.name) continue;
    try {
      return command.function(argc - 1, argv + 1);
    } catch (const mvf::InternalCheckError& error) {
      // A bug, not the input: said so, with the file's name and line for the report, not the
      // build machine's path.
      std::fprintf(stderr, "mvfusion %s: internal error: %s; this is a bug in mvfusion, please report it (%s)\n",
                   command.name, error.description().c_str(),
                   std::filesystem::path(error.location()).filename().string().c_str());
      return 1;
    } catch (const std::exception& error) {
      std::fprintf(stderr, "mvfusion %s: error: %s\n", command.name, error.what());
      return 1;
    }
  }
  std::fprintf(stderr, "mvfusion: error: unknown command '%s' (see mvfusion help)\n", argv[1]);
  return 2;
}
