#include "mvf/integration/integration.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(ExplainedByKnownObjects, APrimitiveFittedToAPosedKnownObjectIsThatObject) {
  SceneModel model;
  const Rigid3d box_pose = Rigid3d::FromRotationVector({0, 0, 0.5}, {0.1, 0.0, 0.05});
  // Level 2's solid on the known box (a little larger and turned), one elsewhere, one that only
  // touches the box.
  model.primitives.push_back({Primitive::Cuboid(box_pose * Rigid3d::FromRotationVector({0, 0, 0.1}, {0.003, 0, 0}),
                                                {0.085, 0.062, 0.1}),
                              0.9, 5, ""});
  model.primitives.push_back({Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.2, 0, 0.06}), 0.03, 0.12), 0.9, 5, ""});
  model.primitives.push_back({Primitive::Cylinder(box_pose * Rigid3d({1, 0, 0, 0}, {0.07, 0, 0}), 0.03, 0.1), 0.9, 5, ""});
  model.objects.push_back({"Box", box_pose, 0.8, 20});
  const std::vector<ObjectModel> models = {MakeObjectModel("Box", MakeBoxMesh({0.08, 0.06, 0.1}), Symmetry::kNone)};
  EXPECT_EQ(ExplainedByKnownObjects(model, models, {}), (std::vector<bool>{true, false, false}));
  // Without its model, an object explains nothing.
  EXPECT_EQ(ExplainedByKnownObjects(model, {}, {}), (std::vector<bool>{false, false, false}));
}

}  // namespace
}  // namespace mvf
