// groundtruth.json: the truth of a capture, read only by `eval`, tests and benchmarks, never by
// the pipeline. Format in docs/formats.md.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

inline constexpr const char* kGroundTruthFormat = "mvfusion-groundtruth/1";

struct GroundTruthObject {
  std::string name;  // a name of scene.json's objects
  Rigid3d world_from_object;
  int instance_id = 0;  // value in truth/instance masks; 0 when unknown
};

struct GroundTruthPrimitive {
  Primitive shape;
  int instance_id = 0;
  // What the object is, where `shape` is only its best fit: "bottle", "rounded_box", ...
  // (synth/layout.h); "primitive" for a perfect one.
  std::string kind = "primitive";
  // Where `shape` is only its best fit and not itself exact: the object's true surface, a PLY
  // triangle mesh in the world frame, metres, relative to the capture folder; empty otherwise.
  std::string mesh;
};

struct GroundTruth {
  std::vector<Rigid3d> world_from_camera;  // true poses, in scene.json's frame order
  std::vector<GroundTruthObject> objects;
  std::vector<GroundTruthPrimitive> primitives;  // the unknown objects
  std::string surface;  // relative path of the dense surface samples (PLY); empty if none
  // The constant hand-eye error of the kinematic poses when the generator knows it:
  // kinematic world_from_camera = true world_from_camera * true_camera_from_kinematic_camera
  // (times per-frame noise).
  std::optional<Rigid3d> true_camera_from_kinematic_camera;
};

// The rendered true depth of frame `frame` (docs/formats.md): `capture_folder`/truth/depth/NNNNNN.png.
std::filesystem::path TrueDepthPath(const std::filesystem::path& capture_folder, std::size_t frame);

// The placed known objects of `truth` as solids: the bounding box of each one's mesh (scaled to
// metres) at its true pose. Throws std::runtime_error for a name that `capture` lacks or a mesh
// that does not load.
struct Capture;
std::vector<Primitive> KnownObjectSolids(const Capture& capture, const GroundTruth& truth);

// Visible pixels of every placed known object in every frame, from the generator's
// `capture_folder`/truth/keypoints.json: [frame][object in groundtruth.json order]. Throws
// std::runtime_error naming the file and the field when it is missing or malformed.
std::vector<std::vector<int>> ReadTrueVisiblePixels(const std::filesystem::path& capture_folder);

// Reads and validates `file`. When `expected_frames` > 0 the frame count must match it.
// Throws std::runtime_error naming the file, field and problem.
GroundTruth ReadGroundTruth(const std::filesystem::path& file, std::size_t expected_frames = 0);
void WriteGroundTruth(const GroundTruth& truth, const std::filesystem::path& file);

}  // namespace mvf
