// Helpers shared by the commands.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "mvf/util/options.h"
#include "mvf/util/registry.h"

namespace mvf::cli {

// The JSON of `--config FILE` if it is among the arguments (read before the flags are parsed,
// so that flags override the file), else nullopt. Throws naming the file when it is unreadable.
std::optional<nlohmann::json> PreloadConfig(int argc, char** argv);

// Adds `--config` (for --help; the value is read by PreloadConfig) and `--threads` to `app`.
// The thread limit takes effect once ApplyThreads() is called after parsing.
struct CommonFlags {
  std::string config;
  int threads = 0;  // 0 = all cores
  std::unique_ptr<tbb::global_control> limit;
  void Add(CLI::App& app);
  void ApplyThreads();
};

// A flag whose value is one of the names of enum E (util/options.h): its help lists them, and
// another value is a usage error.
template <class E>
void AddChoice(CLI::App& app, const std::string& flag, E* value, const std::string& help) {
  app.add_option_function<std::string>(
         flag, [value](const std::string& name) { *value = ParseEnum<E>(name); },
         help + ": " + EnumChoices<E>() + " (default " + EnumName(*value) + ")")
      ->check(CLI::IsMember(EnumNameList<E>()));
}

// A flag choosing a backend of `choice`'s registry (util/registry.h): its help lists the
// registered names, and another value is a usage error.
inline void AddBackendChoice(CLI::App& app, const std::string& flag, BackendChoice* choice, const std::string& help) {
  app.add_option_function<std::string>(
         flag, [choice](const std::string& name) { choice->SetBackend(name); },
         help + ": " + choice->registry().Choices() + " (default " + choice->backend() + ")")
      ->check(CLI::IsMember(choice->registry().Names()));
}

// Parses with CLI11; prints help or usage errors itself. Returns an exit code to return now
// (0 after --help, 2 on a usage error), or nullopt to go on.
std::optional<int> Parse(CLI::App& app, int argc, char** argv);

}  // namespace mvf::cli
