#include "mvf/cli/common.h"

#include <cstring>

#include "mvf/io/json_fields.h"

namespace mvf::cli {

std::optional<nlohmann::json> PreloadConfig(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string value;
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      value = argv[i + 1];
    } else if (std::strncmp(argv[i], "--config=", 9) == 0) {
      value = argv[i] + 9;
    } else {
      continue;
    }
    nlohmann::json json = ReadJsonFile(value);
    if (!json.is_object()) throw std::runtime_error(value + ": a config file must hold a JSON object");
    return json;
  }
  return std::nullopt;
}

void CommonFlags::Add(CLI::App& app) {
  app.add_option("--config", config, "JSON file with options (flags given too override it)");
  app.add_option("--threads", threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
}

void CommonFlags::ApplyThreads() {
  if (threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(threads));
  }
}

std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  }
  return std::nullopt;
}

}  // namespace mvf::cli
