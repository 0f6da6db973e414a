#include "mvf/integration/integration.h"

#include <algorithm>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(IntegrationOptions, min_known_overlap, min_shape_share)

bool IntegrationOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("min_known_overlap", min_known_overlap, 0.0, 1.0)
      .InRange("min_shape_share", min_shape_share, 0.0, 1.0);
}

std::vector<std::optional<Primitive>> KnownObjectCuboids(const SceneModel& model, const std::vector<ObjectModel>& models) {
  std::vector<std::optional<Primitive>> cuboids;
  for (const SceneObject& object : model.objects) {
    const ObjectModel* known = FindObjectModel(models, object.name);
    cuboids.push_back(known ? std::optional(known->CuboidSolid(object.world_from_object)) : std::nullopt);
  }
  return cuboids;
}

std::vector<bool> InsideLargerSolids(const SceneModel& model, const std::vector<ObjectModel>& models,
                                     const IntegrationOptions& options) {
  THROW_CHECK_OPTIONS(options);
  const std::vector<std::optional<Primitive>> cuboids = KnownObjectCuboids(model, models);
  std::vector<std::vector<Eigen::Vector3d>> cuboid_samples;
  for (const std::optional<Primitive>& cuboid : cuboids) {
    cuboid_samples.push_back(cuboid ? VolumeSamples(*cuboid, 8) : std::vector<Eigen::Vector3d>{});
  }
  std::vector<bool> inside(model.objects.size(), false);
  for (const ScenePrimitive& primitive : model.primitives) {
    // Half or more of object `o`'s cuboid inside the solid.
    const auto held = [&](std::size_t o) {
      return cuboids[o] && ShareInside(cuboid_samples[o], primitive.shape) >= 0.5;
    };
    const auto by_shape = [&](std::size_t o) { return model.objects[o].detector == "shape"; };
    bool holds_keypoint_object = false;
    for (std::size_t o = 0; o < model.objects.size() && !holds_keypoint_object; ++o) {
      holds_keypoint_object = !by_shape(o) && held(o);
    }
    if (holds_keypoint_object) continue;
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(primitive.shape, 8);
    for (std::size_t o = 0; o < model.objects.size(); ++o) {
      if (by_shape(o) && held(o) && ShareInside(samples, *cuboids[o]) < options.min_shape_share) inside[o] = true;
    }
  }
  return inside;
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
