#include "mvf/io/json_fields.h"

#include <cmath>
#include <stdexcept>

#include "mvf/io/atomic_file.h"
#include "mvf/util/options_json.h"

namespace mvf {

nlohmann::json ReadJsonFile(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw std::runtime_error(file.string() + ": file not found");
  const std::string text = ReadFileToString(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& error) {
    throw std::runtime_error(file.string() + ": invalid JSON at byte " +
                             std::to_string(error.byte) + ": " + error.what());
  } catch (const nlohmann::json::exception& error) {  // e.g. a number too large for a double
    throw std::runtime_error(file.string() + ": invalid JSON: " + error.what());
  }
}

std::string Field(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string Field(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

void JsonFields::Fail(const std::string& field, const std::string& problem) const {
  throw std::runtime_error(file_.string() + ": " + (field.empty() ? "" : field + ": ") + problem);
}

const nlohmann::json& JsonFields::Member(const nlohmann::json& object, const std::string& field,
                                         const std::string& key) const {
  const nlohmann::json* member = OptionalMember(object, field, key);
  if (!member) Fail(Field(field, key), "missing");
  return *member;
}

const nlohmann::json* JsonFields::OptionalMember(const nlohmann::json& object,
                                                 const std::string& field,
                                                 const std::string& key) const {
  if (!object.is_object()) Fail(field, "expected an object");
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return nullptr;
  return &*it;
}

double JsonFields::Number(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_number()) Fail(field, "expected a number, got " + std::string(value.type_name()));
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(field, "not a finite number");
  return number;
}

double JsonFields::PositiveNumber(const nlohmann::json& value, const std::string& field) const {
  const double number = Number(value, field);
  if (number <= 0) Fail(field, "must be positive, got " + value.dump());
  return number;
}

int JsonFields::Integer(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_number_integer()) Fail(field, "expected an integer, got " + value.dump());
  return value.get<int>();
}

std::string JsonFields::String(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_string()) Fail(field, "expected a string, got " + std::string(value.type_name()));
  return value.get<std::string>();
}

bool JsonFields::Bool(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_boolean()) Fail(field, "expected true or false, got " + std::string(value.type_name()));
  return value.get<bool>();
}

const nlohmann::json& JsonFields::Array(const nlohmann::json& value, const std::string& field,
                                        int size) const {
  if (!value.is_array()) Fail(field, "expected an array, got " + std::string(value.type_name()));
  if (size >= 0 && value.size() != static_cast<std::size_t>(size)) {
    Fail(field, "expected " + std::to_string(size) + " elements, got " +
                    std::to_string(value.size()));
  }
  return value;
}

Eigen::Vector3d JsonFields::Vector3(const nlohmann::json& value, const std::string& field) const {
  Array(value, field, 3);
  return Eigen::Vector3d(Number(value[0], Field(field, 0)), Number(value[1], Field(field, 1)),
                         Number(value[2], Field(field, 2)));
}

Eigen::Matrix4d JsonFields::Matrix4(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_array() || value.size() != 4) Fail(field, "expected 4 rows of 4 numbers");
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    const nlohmann::json& row = value[r];
    if (!row.is_array() || row.size() != 4) {
      Fail(Field(field, r), "expected a row of 4 numbers (matrices are 4 rows of 4 numbers)");
    }
    for (int c = 0; c < 4; ++c) matrix(r, c) = Number(row[c], Field(Field(field, r), c));
  }
  return matrix;
}

Rigid3d JsonFields::Rigid(const nlohmann::json& value, const std::string& field) const {
  std::string why;
  const std::optional<Rigid3d> transform =
      Rigid3d::FromMatrix(Matrix4(value, field), kRotationTolerance, &why);
  if (!transform) Fail(field, "not a rigid transform: " + why);
  return *transform;
}

Primitive JsonFields::ReadPrimitive(const nlohmann::json& value, const std::string& at) const {
  const std::string type_name = String(Member(value, at, "type"), Field(at, "type"));
  const std::optional<Primitive::Type> type = ParsePrimitiveType(type_name);
  if (!type) Fail(Field(at, "type"), "expected \"cuboid\" or \"cylinder\", got \"" + type_name + "\"");
  const Rigid3d pose = Rigid(Member(value, at, "world_from_shape"), Field(at, "world_from_shape"));
  if (*type == Primitive::Type::kCuboid) {
    const Eigen::Vector3d size = Vector3(Member(value, at, "size"), Field(at, "size"));
    if ((size.array() <= 0).any()) Fail(Field(at, "size"), "sizes must be positive");
    return Primitive::Cuboid(pose, size);
  }
  return Primitive::Cylinder(pose, PositiveNumber(Member(value, at, "radius"), Field(at, "radius")),
                             PositiveNumber(Member(value, at, "height"), Field(at, "height")));
}

nlohmann::json PrimitiveToJson(const Primitive& shape) {
  nlohmann::json json = {{"type", PrimitiveTypeName(shape.type)},
                         {"world_from_shape", RigidToJson(shape.world_from_shape)}};
  if (shape.type == Primitive::Type::kCuboid) {
    json["size"] = Vector3ToJson(shape.size);
  } else {
    json["radius"] = shape.radius();
    json["height"] = shape.height();
  }
  return json;
}

void RejectUnknownKeys(const nlohmann::json& given, const nlohmann::json& reference, const std::string& context) {
  if (const std::optional<std::string> key = UnknownOptionKey(given, reference)) {
    throw std::runtime_error(context + ": unknown option '" + *key + "'");
  }
}

nlohmann::json RigidToJson(const Rigid3d& transform) {
  const Eigen::Matrix4d m = transform.ToMatrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  }
  return rows;
}

nlohmann::json Vector3ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace mvf
