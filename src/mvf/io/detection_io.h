// Per-frame detection files: how users bring the cuboid keypoints of any detector to Level 3
// (format in docs/formats.md, "mvfusion-detections/1"). One file per frame, named after the
// frame's image: images/000012.png -> DIR/000012.json.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/cuboid_keypoints.h"

namespace mvf {

inline constexpr const char* kDetectionsFormat = "mvfusion-detections/1";

// DIR/<stem of image>.json.
std::filesystem::path DetectionFilePath(const std::filesystem::path& folder, const std::string& image);

// Reads one detection file. Every name must be in `object_names`. Throws std::runtime_error
// naming the file, the field and the problem.
std::vector<CuboidDetection> ReadDetectionFile(const std::filesystem::path& file,
                                               const std::vector<std::string>& object_names);

// Writes one detection file atomically (missing keypoints as null).
void WriteDetectionFile(const std::filesystem::path& file, const std::string& image,
                        const std::vector<CuboidDetection>& detections);

}  // namespace mvf
