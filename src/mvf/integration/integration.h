// Where the levels meet: known objects win over primitives. Level 2 fits solids to every object
// on the table, known ones included; once Level 3 has posed a known object, a primitive that its
// model explains is that object and is not reported twice.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct IntegrationOptions {
  // A primitive with at least this share of its volume inside a posed known object's cuboid is
  // that object, (0, 1].
  double min_known_overlap = 0.5;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(IntegrationOptions);

// Per object of `model.objects`: its model's DOPE cuboid at its pose (ObjectModel::CuboidSolid),
// or nullopt when `models` has no model of that name.
std::vector<std::optional<Primitive>> KnownObjectCuboids(const SceneModel& model, const std::vector<ObjectModel>& models);

// Per primitive of `model`: whether a known object of `model.objects` explains it (models by
// name; objects without a model explain nothing).
std::vector<bool> ExplainedByKnownObjects(const SceneModel& model, const std::vector<ObjectModel>& models,
                                          const IntegrationOptions& options);

}  // namespace mvf
