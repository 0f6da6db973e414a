#include "mvf/util/check.h"

#include <spdlog/spdlog.h>

namespace mvf::internal {

namespace {
std::string Describe(const char* file, int line, const char* condition,
                     const std::string& message) {
  std::string text = std::string(file) + ":" + std::to_string(line) + ": check failed: " + condition;
  if (!message.empty()) text += " (" + message + ")";
  return text;
}
}  // namespace

void CheckFailed(const char* file, int line, const char* condition, const std::string& message) {
  spdlog::critical("{}", Describe(file, line, condition, message));
  spdlog::default_logger()->flush();
  std::abort();
}

void ThrowCheckFailed(const char* file, int line, const char* condition,
                      const std::string& message) {
  throw std::invalid_argument(Describe(file, line, condition, message));
}

}  // namespace mvf::internal
