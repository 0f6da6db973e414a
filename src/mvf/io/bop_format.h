// The conventions of the BOP format (docs/references.md, BOP) that its importer
// (import/text_captures.cc) and its exporter (export/bop_export.cc) share: ids in file names,
// objects' names, millimetres, rotations as 9 numbers row-major.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace mvf::bop {

// BOP's translations and model vertices are in millimetres: read times the first, written times
// the second.
inline constexpr double kMetresPerMillimetre = 1e-3;
inline constexpr double kMillimetresPerMetre = 1e3;

// The six-digit stem of an id in BOP's file names: "000042" (images rgb/000042.png, scenes
// test/000042/, models obj_000042.ply).
std::string Id6(int id);

// The name of BOP object `obj_id` as a known object of a capture: "obj_000042"; and its id back
// from such a name (nullopt for any other name).
std::string ObjectName(int obj_id);
std::optional<int> ObjectIdOfName(std::string_view name);

// A model's PLY in a dataset's models/ folder: "obj_000042.ply".
std::string ModelFileName(int obj_id);

// cam_R_*: the rotation's 9 numbers, row-major; cam_t_*: the translation in millimetres.
nlohmann::json RotationJson(const Eigen::Matrix3d& rotation);
nlohmann::json MillimetresJson(const Eigen::Vector3d& metres);

}  // namespace mvf::bop
