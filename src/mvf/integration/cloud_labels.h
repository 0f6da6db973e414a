// Which part of the scene each point of the dense cloud belongs to: a known object (at its fused
// pose), a primitive, the table, or none of them (what a planner must still treat as unknown).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/point_cloud.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct CloudLabelOptions {
  // A point inside a solid or within this distance of its surface (or of the table plane) is
  // explained by it; the nearest explanation wins, known objects on ties. Metres, (0, 0.1].
  double max_distance_m = 0.01;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(CloudLabelOptions);

enum class PointLabel : std::uint8_t { kNone = 0, kTable = 1, kPrimitive = 2, kKnownObject = 3 };

struct CloudLabels {
  std::vector<PointLabel> label;  // per point
  std::vector<int> index;         // per point: into the model's primitives or objects; -1 otherwise
  std::size_t Count(PointLabel which) const;
};

// A known object is its DOPE cuboid at its pose (ObjectModel::CuboidSolid); `models` by name (an
// object without one labels nothing).
CloudLabels LabelCloud(const PointCloud& cloud, const SceneModel& model, const std::vector<ObjectModel>& models,
                       const CloudLabelOptions& options = {});

// Binary little-endian PLY: x y z (float), red green blue (uchar, when the cloud has colours),
// label (uchar, PointLabel) and index (int); written atomically. Open3D writes no extra
// properties, hence a writer of its own (a header and packed rows).
void WriteLabelledCloudPly(const std::filesystem::path& path, const PointCloud& cloud, const CloudLabels& labels);

}  // namespace mvf
