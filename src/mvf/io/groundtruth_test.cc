#include "mvf/io/groundtruth.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/io/capture.h"
#include "mvf/io/mesh_io.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(KnownObjectSolids, UseTheCuboidOfSceneJsonWhereItGivesOne) {
  testing::ScopedTempDir dir;
  WriteMeshPly(dir.path() / "box.ply", MakeBoxMesh({0.08, 0.06, 0.1}), {});
  Capture capture;
  capture.folder = dir.path();
  capture.objects.push_back({"Box", "box.ply", 1.0, Symmetry::kNone, std::nullopt});
  // A cuboid that is not the mesh's bounding box: a printed label box around a part of it.
  capture.objects.push_back({"Label", "box.ply", 1.0, Symmetry::kNone,
                             Eigen::AlignedBox3d(Eigen::Vector3d(-0.01, 0.0, 0.02), Eigen::Vector3d(0.03, 0.02, 0.05))});
  GroundTruth truth;
  const Rigid3d pose = Rigid3d::FromRotationVector({0, 0, 0.5}, {0.1, 0.2, 0.05});
  truth.objects.push_back({"Box", pose, 1});
  truth.objects.push_back({"Label", pose, 2});
  const std::vector<Primitive> solids = KnownObjectSolids(capture, truth);
  ASSERT_EQ(solids.size(), 2u);
  EXPECT_TRUE(solids[0].size.isApprox(Eigen::Vector3d(0.08, 0.06, 0.1), 1e-6)) << solids[0].size.transpose();
  EXPECT_TRUE(solids[0].world_from_shape.translation.isApprox(pose.translation, 1e-6));
  EXPECT_TRUE(solids[1].size.isApprox(Eigen::Vector3d(0.04, 0.02, 0.03), 1e-9));
  EXPECT_TRUE(solids[1].world_from_shape.translation.isApprox(pose * Eigen::Vector3d(0.01, 0.01, 0.035), 1e-9));
  truth.objects.push_back({"Missing", pose, 3});
  EXPECT_THROW(KnownObjectSolids(capture, truth), std::runtime_error);
}

}  // namespace
}  // namespace mvf
