#include "mvf/scene/integration.h"

#include <algorithm>

#include "mvf/util/check.h"

namespace mvf {

bool IntegrationOptions::Check(std::string* why) const {
  if (!(min_known_overlap > 0 && min_known_overlap <= 1)) return *why = "min_known_overlap must be in (0, 1]", false;
  return true;
}

std::vector<bool> ExplainedByKnownObjects(const SceneModel& model, const std::vector<ObjectModel>& models,
                                          const IntegrationOptions& options) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  std::vector<bool> explained(model.primitives.size(), false);
  for (std::size_t p = 0; p < model.primitives.size(); ++p) {
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(model.primitives[p].shape, 8);
    for (const SceneObject& object : model.objects) {
      const auto known = std::find_if(models.begin(), models.end(), [&](const ObjectModel& m) { return m.name == object.name; });
      if (known == models.end()) continue;
      if (ShareInside(samples, known->CuboidSolid(object.world_from_object)) >= options.min_known_overlap) {
        explained[p] = true;
      }
    }
  }
  return explained;
}

}  // namespace mvf
