#include "mvf/util/check.h"

#include <spdlog/spdlog.h>

namespace mvf::internal {

namespace {
std::string Location(const char* file, int line) { return std::string(file) + ":" + std::to_string(line); }
std::string Describe(const char* condition, const std::string& message) {
  std::string text = std::string("check failed: ") + condition;
  if (!message.empty()) text += " (" + message + ")";
  return text;
}
}  // namespace

void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  spdlog::critical("{}: {}", Location(file, line), Describe(condition, message));
  spdlog::default_logger()->flush();
  std::abort();
}

void ThrowCheckFailed(const char* file, int line, const char* condition,
                      const std::string& message) {
  throw InternalCheckError(Location(file, line), Describe(condition, message));
}

}  // namespace mvf::internal
