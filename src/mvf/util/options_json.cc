#include "mvf/util/options_json.h"

namespace mvf {

std::optional<std::string> UnknownOptionKey(const nlohmann::json& given, const nlohmann::json& reference) {
  if (given.is_object() && reference.is_object()) {
    if (reference.empty()) return std::nullopt;  // a map with free keys
    for (const auto& [key, value] : given.items()) {
      const auto it = reference.find(key);
      if (it == reference.end()) return key;
      if (std::optional<std::string> inner = UnknownOptionKey(value, *it)) {
        return key + ((*inner)[0] == '[' ? "" : ".") + *inner;
      }
    }
  } else if (given.is_array() && reference.is_array() && !reference.empty()) {
    for (std::size_t i = 0; i < given.size(); ++i) {
      if (std::optional<std::string> inner = UnknownOptionKey(given[i], reference[0])) {
        return "[" + std::to_string(i) + "]" + ((*inner)[0] == '[' ? "" : ".") + *inner;
      }
    }
  }
  return std::nullopt;
}

}  // namespace mvf
