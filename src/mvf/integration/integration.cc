#include "mvf/integration/integration.h"

#include <algorithm>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(IntegrationOptions, min_known_overlap)

bool IntegrationOptions::Check(std::string* why) const {
  return OptionChecks(why).InOpenClosed("min_known_overlap", min_known_overlap, 0.0, 1.0);
}

std::vector<std::optional<Primitive>> KnownObjectCuboids(const SceneModel& model, const std::vector<ObjectModel>& models) {
  std::vector<std::optional<Primitive>> cuboids;
  for (const SceneObject& object : model.objects) {
    const ObjectModel* known = FindObjectModel(models, object.name);
    cuboids.push_back(known ? std::optional(known->CuboidSolid(object.world_from_object)) : std::nullopt);
  }
  return cuboids;
}

std::vector<bool> ExplainedByKnownObjects(const SceneModel& model, const std::vector<ObjectModel>& models,
                                          const IntegrationOptions& options) {
  THROW_CHECK_OPTIONS(options);
  const std::vector<std::optional<Primitive>> cuboids = KnownObjectCuboids(model, models);
  std::vector<bool> explained(model.primitives.size(), false);
  for (std::size_t p = 0; p < model.primitives.size(); ++p) {
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(model.primitives[p].shape, 8);
    for (const std::optional<Primitive>& cuboid : cuboids) {
      if (cuboid && ShareInside(samples, *cuboid) >= options.min_known_overlap) explained[p] = true;
    }
  }
  return explained;
}

}  // namespace mvf
