#include "mvf/scene/integration.h"

#include <algorithm>

#include "mvf/util/check.h"

namespace mvf {

bool IntegrationOptions::Check(std::string* why) const {
  if (!(min_known_overlap > 0 && min_known_overlap <= 1)) return *why = "min_known_overlap must be in (0, 1]", false;
  return true;
}

namespace {

// Points on an 8 x 8 x 8 grid through the solid's volume (a cylinder's round only), world frame.
std::vector<Eigen::Vector3d> VolumeSamples(const Primitive& shape) {
  constexpr int kSteps = 8;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < kSteps; ++i) {
    for (int j = 0; j < kSteps; ++j) {
      for (int k = 0; k < kSteps; ++k) {
        const Eigen::Vector3d t((i + 0.5) / kSteps - 0.5, (j + 0.5) / kSteps - 0.5, (k + 0.5) / kSteps - 0.5);
        const Eigen::Vector3d p = t.cwiseProduct(shape.size);
        if (shape.type == Primitive::Type::kCylinder && p.head<2>().norm() > shape.radius()) continue;
        points.push_back(shape.world_from_shape * p);
      }
    }
  }
  return points;
}

}  // namespace

std::vector<bool> ExplainedByKnownObjects(const SceneModel& model, const std::vector<ObjectModel>& models,
                                          const IntegrationOptions& options) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  std::vector<bool> explained(model.primitives.size(), false);
  for (std::size_t p = 0; p < model.primitives.size(); ++p) {
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(model.primitives[p].shape);
    for (const SceneObject& object : model.objects) {
      const auto known = std::find_if(models.begin(), models.end(), [&](const ObjectModel& m) { return m.name == object.name; });
      if (known == models.end() || samples.empty()) continue;
      const Rigid3d object_from_world = object.world_from_object.Inverse();
      const auto inside = std::count_if(samples.begin(), samples.end(), [&](const Eigen::Vector3d& s) {
        return known->cuboid.contains(object_from_world * s);
      });
      if (static_cast<double>(inside) >= options.min_known_overlap * samples.size()) explained[p] = true;
    }
  }
  return explained;
}

}  // namespace mvf
