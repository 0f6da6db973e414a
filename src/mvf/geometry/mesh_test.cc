#include "mvf/geometry/mesh.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Signed volume by the divergence theorem: positive iff triangles wind outward.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    volume += mesh.vertices[t[0]].cast<double>().dot(
                  mesh.vertices[t[1]].cast<double>().cross(mesh.vertices[t[2]].cast<double>())) /
              6.0;
  }
  return volume;
}

TEST(MakeBoxMesh, IsClosedOutwardWithExactVolume) {
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_NEAR(SignedVolume(box), 0.006, 1e-9);
  EXPECT_TRUE(box.HasUvs());
}

TEST(MakeCylinderMesh, ApproachesAnalyticVolume) {
  const TriangleMesh cylinder = MakeCylinderMesh(0.05, 0.2, 128);
  EXPECT_NEAR(SignedVolume(cylinder), M_PI * 0.05 * 0.05 * 0.2, 2e-3 * M_PI * 0.05 * 0.05 * 0.2);
  EXPECT_TRUE(cylinder.HasUvs());
  EXPECT_EQ(cylinder.vertex_normals.size(), cylinder.vertices.size());
}

TEST(SampleSurface, DensityMatchesSpacingAndPointsLieOnSurface) {
  Rng rng(testing::TestSeed());
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.1, 0.1, 0.1));
  const SurfaceSamples samples = SampleSurface(box, 0.005, rng);
  EXPECT_NEAR(static_cast<double>(samples.points.size()), 0.06 / 0.000025, 1.0);
  for (const Eigen::Vector3f& p : samples.points) {
    EXPECT_NEAR(p.cwiseAbs().maxCoeff(), 0.05f, 1e-6f);
  }
}

}  // namespace
}  // namespace mvf
