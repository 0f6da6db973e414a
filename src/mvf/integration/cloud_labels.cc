#include "mvf/integration/cloud_labels.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include <tbb/parallel_for.h>

#include "mvf/integration/integration.h"
#include "mvf/io/atomic_file.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(CloudLabelOptions, max_distance_m)

bool CloudLabelOptions::Check(std::string* why) const {
  return OptionChecks(why).InOpenClosed("max_distance_m", max_distance_m, 0.0, 0.1);
}

std::size_t CloudLabels::Count(PointLabel which) const { return std::count(label.begin(), label.end(), which); }

CloudLabels LabelCloud(const PointCloud& cloud, const SceneModel& model, const std::vector<ObjectModel>& models,
                       const CloudLabelOptions& options) {
  THROW_CHECK_OPTIONS(options);
  // Candidates in order of precedence on equal distance: known objects, primitives.
  struct Solid {
    Primitive shape;
    PointLabel label;
    int index;
  };
  std::vector<Solid> solids;
  const std::vector<std::optional<Primitive>> cuboids = KnownObjectCuboids(model, models);
  for (std::size_t k = 0; k < cuboids.size(); ++k) {
    if (cuboids[k]) solids.push_back({*cuboids[k], PointLabel::kKnownObject, static_cast<int>(k)});
  }
  for (std::size_t k = 0; k < model.primitives.size(); ++k) {
    solids.push_back({model.primitives[k].shape, PointLabel::kPrimitive, static_cast<int>(k)});
  }
  CloudLabels labels;
  labels.label.assign(cloud.points.size(), PointLabel::kNone);
  labels.index.assign(cloud.points.size(), -1);
  tbb::parallel_for(std::size_t{0}, cloud.points.size(), [&](std::size_t i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    double best = options.max_distance_m;
    for (const Solid& solid : solids) {
      const double distance = std::max(0.0, solid.shape.SignedDistance(p));
      if (distance <= best && (labels.label[i] == PointLabel::kNone || distance < best)) {
        best = distance;
        labels.label[i] = solid.label;
        labels.index[i] = solid.index;
      }
    }
    if (model.table_plane) {
      const double distance = std::abs(model.table_plane->head<3>().dot(p) + model.table_plane->w());
      if (distance < best || (labels.label[i] == PointLabel::kNone && distance <= best)) {
        labels.label[i] = PointLabel::kTable;
        labels.index[i] = -1;
      }
    }
  });
  return labels;
}

void WriteLabelledCloudPly(const std::filesystem::path& path, const PointCloud& cloud, const CloudLabels& labels) {
  THROW_CHECK(labels.label.size() == cloud.points.size() && labels.index.size() == cloud.points.size());
  const bool colours = cloud.HasColors();
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment mvfusion labelled cloud: label 0 none, 1 table, "
                       "2 primitive, 3 known object; index into scene_model.json's primitives or objects, -1 none\n"
                       "element vertex " + std::to_string(cloud.points.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colours) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "property uchar label\nproperty int index\nend_header\n";
  const std::size_t row = 12 + (colours ? 3 : 0) + 1 + 4;
  std::string bytes = header;
  bytes.resize(header.size() + row * cloud.points.size());
  static_assert(std::endian::native == std::endian::little, "the PLY rows are written in native byte order");
  tbb::parallel_for(std::size_t{0}, cloud.points.size(), [&](std::size_t i) {
    char* out = bytes.data() + header.size() + row * i;
    std::memcpy(out, cloud.points[i].data(), 12);
    out += 12;
    if (colours) {
      for (int c = 0; c < 3; ++c) {
        *out++ = static_cast<char>(static_cast<std::uint8_t>(std::clamp(cloud.colors[i][c], 0.0f, 1.0f) * 255.0f + 0.5f));
      }
    }
    *out++ = static_cast<char>(labels.label[i]);
    const std::int32_t index = labels.index[i];
    std::memcpy(out, &index, 4);
  });
  WriteFileAtomically(path, bytes);
}

}  // namespace mvf
