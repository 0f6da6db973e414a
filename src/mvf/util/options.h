// What every `FooOptions` struct shares (docs/architecture.md, "Options"):
//   - its JSON binding, declared in its header beside the struct (MVF_DECLARE_OPTIONS_JSON) and
//     defined in its .cc beside its Check() (MVF_DEFINE_OPTIONS_JSON), which fails to compile
//     when a field of the struct is not bound;
//   - its Check(), written with OptionChecks, whose messages name the field's full key and its
//     value: "shapes.refinement.free_space_views = -1: must be >= 0";
//   - string choices as enums with one name table (MVF_DEFINE_ENUM_NAMES), which JSON, Check()
//     and the CLI all read.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mvf {

namespace options_internal {

template <class T>
std::string FormatValue(const T& value) {
  std::ostringstream text;
  if constexpr (std::is_same_v<T, bool>) {
    text << (value ? "true" : "false");
  } else if constexpr (std::is_convertible_v<T, std::string_view>) {
    text << '"' << std::string_view(value) << '"';
  } else if constexpr (requires { value.begin(); value.end(); }) {
    text << '[';
    bool first = true;
    for (const auto& element : value) {
      text << (first ? "" : ", ") << FormatValue(element);
      first = false;
    }
    text << ']';
  } else {
    text << value;
  }
  return text.str();
}

}  // namespace options_internal

// A name table of an enum: MVF_DEFINE_ENUM_NAMES(VotingMethod, {VotingMethod::kSequential,
// "sequential"}, {VotingMethod::kMajority, "majority"}) beside the enum, in its header, at the
// scope of its namespace. It defines EnumNames(E), found by argument-dependent lookup, which
// EnumName, ParseEnum, EnumChoices and the CLI's choices read, and the enum's JSON: its name (an
// unknown name throws, listing the names; nlohmann's own enum JSON would write the number).
#define MVF_DEFINE_ENUM_NAMES(Enum, ...)                                                  \
  inline const std::vector<std::pair<Enum, std::string_view>>& EnumNames(Enum) {         \
    static const std::vector<std::pair<Enum, std::string_view>> names = {__VA_ARGS__};    \
    return names;                                                                         \
  }                                                                                       \
  template <class Json>                                                                   \
  void to_json(Json& json, Enum value) {                                                  \
    json = ::mvf::EnumName(value);                                                        \
  }                                                                                       \
  template <class Json>                                                                   \
  void from_json(const Json& json, Enum& value) {                                         \
    if (!json.is_string()) throw std::runtime_error("expected a string, one of: " + ::mvf::EnumChoices<Enum>()); \
    value = ::mvf::ParseEnum<Enum>(json.template get<std::string>());                     \
  }

// The name of `value` in its table.
template <class E>
std::string EnumName(E value) {
  for (const auto& [e, name] : EnumNames(E{})) {
    if (e == value) return std::string(name);
  }
  throw std::logic_error("an enum value without a name");
}

// The names of E, in table order ("sequential, majority").
template <class E>
std::vector<std::string> EnumNameList() {
  std::vector<std::string> names;
  for (const auto& [e, name] : EnumNames(E{})) names.emplace_back(name);
  return names;
}
template <class E>
std::string EnumChoices() {
  std::string text;
  for (const std::string& name : EnumNameList<E>()) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// The value named `name`; throws std::runtime_error "unknown choice 'x' (one of: a, b)".
template <class E>
E ParseEnum(const std::string& name) {
  for (const auto& [e, n] : EnumNames(E{})) {
    if (n == name) return e;
  }
  throw std::runtime_error("unknown choice '" + name + "' (one of: " + EnumChoices<E>() + ")");
}

// Checks of an options struct's fields. Each check that fails sets `*why` (when given) to
// "KEY = VALUE: REQUIREMENT"; later checks are skipped, so the first failure is the message.
//   return OptionChecks(why).Greater("inlier_threshold", inlier_threshold, 0).Part("ransac", ransac);
class OptionChecks {
 public:
  explicit OptionChecks(std::string* why) : why_(why) {}

  // Fails unless `condition`, naming `key`, `value` and the requirement ("must be > 0").
  template <class T>
  OptionChecks& That(bool condition, std::string_view key, const T& value, std::string_view requirement) {
    if (ok_ && !condition) {
      ok_ = false;
      if (why_) *why_ = std::string(key) + " = " + options_internal::FormatValue(value) + ": " + std::string(requirement);
    }
    return *this;
  }
  template <class T, class B>
  OptionChecks& Greater(std::string_view key, const T& value, const B& bound) {
    return That(value > bound, key, value, "must be > " + options_internal::FormatValue(bound));
  }
  template <class T, class B>
  OptionChecks& AtLeast(std::string_view key, const T& value, const B& bound) {
    return That(value >= bound, key, value, "must be >= " + options_internal::FormatValue(bound));
  }
  template <class T, class B>
  OptionChecks& Less(std::string_view key, const T& value, const B& bound) {
    return That(value < bound, key, value, "must be < " + options_internal::FormatValue(bound));
  }
  template <class T, class B>
  OptionChecks& AtMost(std::string_view key, const T& value, const B& bound) {
    return That(value <= bound, key, value, "must be <= " + options_internal::FormatValue(bound));
  }
  // lo <= value <= hi.
  template <class T, class B>
  OptionChecks& InRange(std::string_view key, const T& value, const B& lo, const B& hi) {
    return That(value >= lo && value <= hi, key, value,
                "must be in [" + options_internal::FormatValue(lo) + ", " + options_internal::FormatValue(hi) + "]");
  }
  // lo < value <= hi.
  template <class T, class B>
  OptionChecks& InOpenClosed(std::string_view key, const T& value, const B& lo, const B& hi) {
    return That(value > lo && value <= hi, key, value,
                "must be in (" + options_internal::FormatValue(lo) + ", " + options_internal::FormatValue(hi) + "]");
  }
  // lo <= value < hi.
  template <class T, class B>
  OptionChecks& InClosedOpen(std::string_view key, const T& value, const B& lo, const B& hi) {
    return That(value >= lo && value < hi, key, value,
                "must be in [" + options_internal::FormatValue(lo) + ", " + options_internal::FormatValue(hi) + ")");
  }
  // lo < value < hi.
  template <class T, class B>
  OptionChecks& InOpen(std::string_view key, const T& value, const B& lo, const B& hi) {
    return That(value > lo && value < hi, key, value,
                "must be in (" + options_internal::FormatValue(lo) + ", " + options_internal::FormatValue(hi) + ")");
  }
  // The nested options `part` at `key`: its own Check(), its message's key prefixed "KEY.".
  template <class O>
  OptionChecks& Part(std::string_view key, const O& part) {
    if (!ok_) return *this;
    std::string sub;
    if (!part.Check(&sub)) {
      ok_ = false;
      if (why_) *why_ = std::string(key) + "." + sub;
    }
    return *this;
  }

  operator bool() const { return ok_; }

 private:
  std::string* why_;
  bool ok_ = true;
};

}  // namespace mvf

// In an options header, in the struct's namespace: declares its JSON binding.
#define MVF_DECLARE_OPTIONS_JSON(Type)                              \
  void to_json(nlohmann::json& json, const Type& options);          \
  void from_json(const nlohmann::json& json, Type& options)

