// Validating access to JSON documents read from disk: every failure throws std::runtime_error
// "FILE: FIELD: PROBLEM", e.g. "scene.json: frames[3].world_from_camera: expected 4 rows".
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

// Parses a JSON file; throws naming the file (missing, unreadable, or the parse error).
nlohmann::json ReadJsonFile(const std::filesystem::path& file);

// Field paths: Field("frames", 3) == "frames[3]", Field("frames[3]", "image") ==
// "frames[3].image".
std::string Field(const std::string& parent, const std::string& key);
std::string Field(const std::string& parent, std::size_t index);

// Tolerance on max |R^T R - I| for rotations read from files (6 printed decimals pass).
inline constexpr double kRotationTolerance = 1e-3;

class JsonFields {
 public:
  explicit JsonFields(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const;

  // `object[key]` where `object` lives at `field`; fails if `object` is not an object or the key
  // is missing.
  const nlohmann::json& Member(const nlohmann::json& object, const std::string& field,
                               const std::string& key) const;
  // Same, but nullptr when the key is absent (or null).
  const nlohmann::json* OptionalMember(const nlohmann::json& object, const std::string& field,
                                       const std::string& key) const;

  double Number(const nlohmann::json& value, const std::string& field) const;
  double PositiveNumber(const nlohmann::json& value, const std::string& field) const;
  int Integer(const nlohmann::json& value, const std::string& field) const;
  std::string String(const nlohmann::json& value, const std::string& field) const;
  bool Bool(const nlohmann::json& value, const std::string& field) const;
  // Fails unless an array, and of `size` elements when size >= 0.
  const nlohmann::json& Array(const nlohmann::json& value, const std::string& field,
                              int size = -1) const;
  Eigen::Vector3d Vector3(const nlohmann::json& value, const std::string& field) const;
  // 4 rows of 4 finite numbers.
  Eigen::Matrix4d Matrix4(const nlohmann::json& value, const std::string& field) const;
  // A Matrix4 that is a rigid transform (see Rigid3d::FromMatrix, kRotationTolerance).
  Rigid3d Rigid(const nlohmann::json& value, const std::string& field) const;
  // {"type": "cuboid", "world_from_shape", "size"} or {"type": "cylinder", "world_from_shape",
  // "radius", "height"}.
  Primitive ReadPrimitive(const nlohmann::json& value, const std::string& field) const;

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

// Throws std::runtime_error "CONTEXT: unknown option 'a.b'" for a key of `given` that
// `reference` (the defaults, as JSON) lacks (util/options_json.h's UnknownOptionKey).
void RejectUnknownKeys(const nlohmann::json& given, const nlohmann::json& reference, const std::string& context);

// Options of type T (util/options.h) from `json`, e.g. a --config file: keys absent keep their
// defaults; a key that `reference` (the defaults as JSON) lacks, a value of the wrong type or an
// unknown choice throws std::runtime_error "CONTEXT: PROBLEM".
template <class T>
T OptionsFromJson(const nlohmann::json& json, const nlohmann::json& reference, const std::string& context) {
  RejectUnknownKeys(json, reference, context);
  try {
    return json.get<T>();
  } catch (const nlohmann::json::exception& error) {
    throw std::runtime_error(context + ": " + error.what());
  } catch (const std::runtime_error& error) {  // an unknown choice (util/options.h)
    throw std::runtime_error(context + ": " + error.what());
  }
}

// A transform as 4 rows of 4 numbers.
nlohmann::json RigidToJson(const Rigid3d& transform);
nlohmann::json Vector3ToJson(const Eigen::Vector3d& v);
// The inverse of JsonFields::ReadPrimitive.
nlohmann::json PrimitiveToJson(const Primitive& shape);

}  // namespace mvf
