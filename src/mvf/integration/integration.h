// Where the levels meet: known objects win over primitives. Level 2 fits solids to every object
// on the table, known ones included; once Level 3 has posed a known object, a primitive that its
// model explains is that object and is not reported twice. A known object that the shape
// detector alone found (geometry, no texture keypoints) inside a Level 2 solid reaching well
// beyond it is part of a larger unknown object (a can's pose on a longer lying cylinder of its
// radius): the solid wins.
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
  // A known object of the shape detector (`detector` "shape") with at least half of its cuboid
  // inside a Level 2 solid of which less than this share lies inside the cuboid is part of that
  // larger object, [0, 1] (0: never). Solids that hold half of a keypoint-detected object's
  // cuboid are left out of the test (touching objects fitted as one, not one larger object).
  double min_shape_share = 0.7;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(IntegrationOptions);

// Per object of `model.objects`: its model's DOPE cuboid at its pose (ObjectModel::CuboidSolid),
// or nullopt when `models` has no model of that name.
std::vector<std::optional<Primitive>> KnownObjectCuboids(const SceneModel& model, const std::vector<ObjectModel>& models);

// Per object of `model.objects`: whether it is a shape detector's object inside a larger Level 2
// solid (IntegrationOptions::min_shape_share); objects without a model are not.
std::vector<bool> InsideLargerSolids(const SceneModel& model, const std::vector<ObjectModel>& models,
                                     const IntegrationOptions& options);

// Per primitive of `model`: whether a known object of `model.objects` explains it (models by
// name; objects without a model explain nothing).
std::vector<bool> ExplainedByKnownObjects(const SceneModel& model, const std::vector<ObjectModel>& models,
                                          const IntegrationOptions& options);

}  // namespace mvf
