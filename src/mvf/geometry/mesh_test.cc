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

// The inner box (a, b, c) grown by a ball of radius r: volume abc + 2r(ab + bc + ca) + pi r^2 (a +
// b + c) + 4/3 pi r^3, every vertex at distance r from the inner box, its normal pointing away.
TEST(MakeRoundedBoxMesh, IsClosedOutwardWithTheVolumeOfARoundedBox) {
  const Eigen::Vector3d size(0.06, 0.09, 0.18);
  const double r = 0.01;
  const TriangleMesh box = MakeRoundedBoxMesh(size, r, 8);
  const Eigen::Vector3d inner = size - Eigen::Vector3d::Constant(2 * r);
  const double a = inner.x(), b = inner.y(), c = inner.z();
  const double volume = a * b * c + 2 * r * (a * b + b * c + c * a) + M_PI * r * r * (a + b + c) + 4.0 / 3 * M_PI * r * r * r;
  EXPECT_NEAR(SignedVolume(box), volume, 2e-3 * volume);
  EXPECT_TRUE(box.HasUvs());
  ASSERT_EQ(box.vertex_normals.size(), box.vertices.size());
  for (std::size_t i = 0; i < box.vertices.size(); ++i) {
    const Eigen::Vector3d p = box.vertices[i].cast<double>();
    const Eigen::Vector3d nearest = p.cwiseMax(-inner / 2).cwiseMin(inner / 2);
    EXPECT_NEAR((p - nearest).norm(), r, 1e-6);
    EXPECT_GT(box.vertex_normals[i].cast<double>().dot(p - nearest), 0.99 * r);
  }
  EXPECT_TRUE(box.BoundingBox().sizes().isApprox(size, 1e-6));
  EXPECT_THROW(MakeRoundedBoxMesh(size, 0.031, 4), std::exception);
}

TEST(MakeCylinderMesh, ApproachesAnalyticVolume) {
  const TriangleMesh cylinder = MakeCylinderMesh(0.05, 0.2, 128);
  EXPECT_NEAR(SignedVolume(cylinder), M_PI * 0.05 * 0.05 * 0.2, 2e-3 * M_PI * 0.05 * 0.05 * 0.2);
  EXPECT_TRUE(cylinder.HasUvs());
  EXPECT_EQ(cylinder.vertex_normals.size(), cylinder.vertices.size());
}

// A cylinder of radius 5 cm and a cone frustum stacked (a bottle's body and shoulder): the
// volumes of the two, the normals pointing out, and the albedo a texture gives its side.
TEST(MakeRevolvedMesh, IsClosedOutwardWithTheVolumeOfItsProfile) {
  const std::vector<Eigen::Vector2d> profile = {{0.05, 0.0}, {0.05, 0.1}, {0.02, 0.13}};
  TriangleMesh mesh = MakeRevolvedMesh(profile, 256);
  const double frustum = M_PI * 0.03 / 3 * (0.05 * 0.05 + 0.05 * 0.02 + 0.02 * 0.02);
  EXPECT_NEAR(SignedVolume(mesh), M_PI * 0.05 * 0.05 * 0.1 + frustum, 1e-3 * (M_PI * 0.05 * 0.05 * 0.1 + frustum));
  EXPECT_TRUE(mesh.HasUvs());
  ASSERT_EQ(mesh.vertex_normals.size(), mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f radial(mesh.vertices[i].x(), mesh.vertices[i].y(), 0);
    if (radial.norm() > 1e-6f) {
      EXPECT_GE(mesh.vertex_normals[i].dot(radial), -1e-6f) << i;
    }
  }
  EXPECT_THROW(MakeRevolvedMesh({{0.05, 0.1}, {0.05, 0.0}}, 16), std::exception);
  // Texture rows: the top half red, the bottom half blue (v up); the first side triangle at
  // v = 0.23 (a third of the way up its edge to the body's top at v = 0.77) is blue.
  cv::Mat texture(4, 1, CV_8UC3, cv::Scalar(255, 0, 0));
  texture.rowRange(0, 2).setTo(cv::Scalar(0, 0, 255));
  mesh.materials[0].texture = texture;
  EXPECT_GT(mesh.AlbedoAt(0, 0.0f, 0.3f).x(), 0.99f);  // BGR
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
