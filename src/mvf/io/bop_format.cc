#include "mvf/io/bop_format.h"

#include <cstdio>

#include <nlohmann/json.hpp>

namespace mvf::bop {

std::string Id6(int id) {
  char text[16];
  std::snprintf(text, sizeof(text), "%06d", id);
  return text;
}

std::string ObjectName(int obj_id) { return "obj_" + Id6(obj_id); }

std::optional<int> ObjectIdOfName(std::string_view name) {
  if (name.size() != 10 || name.substr(0, 4) != "obj_" || name.find_first_not_of("0123456789", 4) != std::string_view::npos) {
    return std::nullopt;
  }
  return std::stoi(std::string(name.substr(4)));
}

std::string ModelFileName(int obj_id) { return ObjectName(obj_id) + ".ply"; }

nlohmann::json RotationJson(const Eigen::Matrix3d& r) {
  return {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
}

nlohmann::json MillimetresJson(const Eigen::Vector3d& t) {
  return {kMillimetresPerMetre * t.x(), kMillimetresPerMetre * t.y(), kMillimetresPerMetre * t.z()};
}

}  // namespace mvf::bop
