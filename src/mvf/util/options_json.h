// The definitions behind util/options.h that need the whole of nlohmann/json: included by the
// .cc files that define an options struct's binding, so that headers include only json_fwd.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "mvf/util/options.h"

namespace mvf {

// The first key of `given` that `reference` (the defaults, as JSON) lacks, as a path from the
// top ("dense.stereo.windw", "views[2].nme"); nullopt when there is none. Recurses into objects,
// and into arrays against the first element of the reference array; an empty object in
// `reference` is a map whose keys are free (e.g. weight files per object name).
std::optional<std::string> UnknownOptionKey(const nlohmann::json& given, const nlohmann::json& reference);

}  // namespace mvf

namespace mvf::options_internal {

// Where a bound field lies in its struct.
struct FieldSpan {
  std::size_t offset, size, align;
};

// Whether `fields`, given in declaration order, are every field of a struct of `size` bytes and
// alignment `align`: each starts where the previous one ends, rounded up to its alignment, and the
// last ends where the struct's tail padding begins. A field left out leaves a gap that no padding
// explains; only a field narrower than the padding it would sit in goes unseen (a bool between
// a bool and a double), which the JSON round-trip test in util/options_test.cc covers.
constexpr bool CoversStruct(std::initializer_list<FieldSpan> fields, std::size_t size, std::size_t align) {
  std::size_t end = 0;
  for (const FieldSpan& field : fields) {
    const std::size_t expected = (end + field.align - 1) / field.align * field.align;
    if (field.offset != expected) return false;
    end = field.offset + field.size;
  }
  return (end + align - 1) / align * align == size;
}

}  // namespace mvf::options_internal

#define MVF_INTERNAL_FIELD_SPAN(field) \
  ::mvf::options_internal::FieldSpan{offsetof(MvfSelf, field), sizeof(MvfSelf::field), alignof(decltype(MvfSelf::field))},

#define MVF_INTERNAL_FIELD_FROM_JSON(field)                                         \
  if (const auto it = nlohmann_json_j.find(#field); it != nlohmann_json_j.end()) { \
    it->get_to(nlohmann_json_t.field);                                            \
  }

// In the struct's .cc, in its namespace, beside its Check(): the JSON binding of every field,
// listed in declaration order. Reading keeps the value of every field the JSON does not name (the
// default, when it reads into a new struct). It does not compile when a field is missing from the
// list or the list is out of order.
#define MVF_DEFINE_OPTIONS_JSON(Type, ...)                                                              \
  void to_json(nlohmann::json& nlohmann_json_j, const Type& nlohmann_json_t) {                          \
    using MvfSelf = Type;                                                                               \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Winvalid-offsetof\"")            \
    static_assert(::mvf::options_internal::CoversStruct(                                               \
                      {NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(MVF_INTERNAL_FIELD_SPAN, __VA_ARGS__))}, \
                      sizeof(MvfSelf), alignof(MvfSelf)),                                               \
                  #Type ": every field must be bound, in declaration order");                            \
    _Pragma("GCC diagnostic pop")                                                                        \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_TO, __VA_ARGS__))                             \
  }                                                                                                     \
  void from_json(const nlohmann::json& nlohmann_json_j, Type& nlohmann_json_t) {                        \
    if (!nlohmann_json_j.is_object()) {                                                                 \
      throw std::runtime_error(std::string("expected an object of options, got ") + nlohmann_json_j.type_name()); \
    }                                                                                                   \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(MVF_INTERNAL_FIELD_FROM_JSON, __VA_ARGS__))                 \
  }
