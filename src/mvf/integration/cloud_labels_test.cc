#include "mvf/integration/cloud_labels.h"

#include <gtest/gtest.h>

#include "mvf/io/mesh_io.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Table z = 0; a box primitive at x = 0.1; a known 5 cm cube at x = -0.1 that Level 2 also
// fitted (a primitive on the same place); one stray point in the air.
TEST(LabelCloud, TheNearestExplanationWinsKnownObjectsOnTies) {
  SceneModel model;
  model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.1, 0, 0.05}), {0.06, 0.06, 0.1}), 0.9, 5, ""});
  model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.1, 0, 0.025}), {0.05, 0.05, 0.05}), 0.9, 5, ""});
  const std::vector<ObjectModel> models = {MakeObjectModel("Cube", MakeBoxMesh({0.05, 0.05, 0.05}), Symmetry::kNone)};
  model.objects.push_back({"Cube", Rigid3d({1, 0, 0, 0}, {-0.1, 0, 0.025}), 0.8, 6});
  PointCloud cloud;
  cloud.points = {{0.3f, 0.2f, 0.002f},     // table
                  {0.13f, 0.0f, 0.06f},     // the box's side
                  {0.1f, 0.0f, 0.104f},     // 4 mm above the box's top
                  {-0.1f, 0.0f, 0.05f},     // the cube's top (and the primitive's)
                  {-0.1f, 0.0f, 0.002f},    // the cube's bottom, 2 mm above the table: the cube
                  {0.3f, 0.2f, 0.3f}};      // in the air
  const CloudLabels labels = LabelCloud(cloud, model, models);
  const std::vector<PointLabel> expected = {PointLabel::kTable,       PointLabel::kPrimitive,   PointLabel::kPrimitive,
                                            PointLabel::kKnownObject, PointLabel::kKnownObject, PointLabel::kNone};
  const std::vector<int> index = {-1, 0, 0, 0, 0, -1};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(labels.label[i], expected[i]) << "point " << i;
    EXPECT_EQ(labels.index[i], index[i]) << "point " << i;
  }
  EXPECT_EQ(labels.Count(PointLabel::kKnownObject), 2u);
}

TEST(WriteLabelledCloudPly, OtherReadersLoadIt) {
  testing::ScopedTempDir dir;
  PointCloud cloud;
  cloud.points = {{0.1f, 0.2f, 0.3f}, {-1.0f, 2.0f, 0.5f}};
  cloud.colors = {{1.0f, 0.0f, 0.0f}, {0.0f, 0.5f, 1.0f}};
  const CloudLabels labels{{PointLabel::kPrimitive, PointLabel::kNone}, {3, -1}};
  WriteLabelledCloudPly(dir.path() / "labelled.ply", cloud, labels);
  const PointCloud read = ReadPointCloudPly(dir.path() / "labelled.ply");  // Open3D
  ASSERT_EQ(read.points.size(), 2u);
  EXPECT_THAT(read.points[1], testing::MatrixNear(cloud.points[1], 1e-6));
  EXPECT_NEAR(read.colors[1].y(), 0.5f, 1.0f / 255);
}

}  // namespace
}  // namespace mvf
