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

TEST(InsideLargerSolids, AShapeDetectionOnALongerCylinderIsPartOfIt) {
  // A can 11 cm long (r 3.3 cm) lying on a solid 18.5 cm long of its radius, found by its shape
  // alone; a second can by its keypoints on another such solid; a third by its shape on a solid
  // of its own size.
  const Rigid3d lying = Rigid3d::FromRotationVector({M_PI / 2, 0, 0}, {0, 0, 0.033});
  const auto at = [&](double x, double y) { return Rigid3d({1, 0, 0, 0}, {x, y, 0}) * lying; };
  SceneModel model;
  model.primitives.push_back({Primitive::Cylinder(at(0, 0), 0.033, 0.185), 0.99, 30, ""});
  model.primitives.push_back({Primitive::Cylinder(at(0.3, 0), 0.033, 0.185), 0.99, 30, ""});
  model.primitives.push_back({Primitive::Cylinder(at(-0.3, 0), 0.034, 0.112), 0.99, 30, ""});
  model.objects.push_back({"Can", at(0, 0.03), 0.44, 15, "shape"});
  model.objects.push_back({"Can", at(0.3, 0.03), 0.6, 20, "keypoints"});
  model.objects.push_back({"Can", at(-0.3, 0), 0.74, 8, "shape"});
  const std::vector<ObjectModel> models = {
      MakeObjectModel("Can", MakeCylinderMesh(0.033, 0.111, 48), Symmetry::kCylindrical)};
  EXPECT_EQ(InsideLargerSolids(model, models, {}), (std::vector<bool>{true, false, false}));
  IntegrationOptions never;
  never.min_shape_share = 0;
  EXPECT_EQ(InsideLargerSolids(model, models, never), (std::vector<bool>{false, false, false}));
  // A solid that holds a keypoint-detected object too is two objects fitted as one, not evidence.
  model.objects.push_back({"Can", at(0, -0.05), 0.6, 20, "keypoints"});
  EXPECT_EQ(InsideLargerSolids(model, models, {}), (std::vector<bool>{false, false, false, false}));
}

}  // namespace
}  // namespace mvf
