#include "mvf/eval/point_cloud_metrics.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

PointCloud Samples(const TriangleMesh& mesh, double spacing, Rng& rng) {
  PointCloud cloud;
  cloud.points = SampleSurface(mesh, spacing, rng).points;
  return cloud;
}

TEST(ComputeFScores, PerfectForTheSameSurfaceAndDropsWithNoiseAndHoles) {
  Rng rng(testing::TestSeed());
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.2, 0.3, 0.1));
  const PointCloud truth = Samples(box, 0.001, rng);
  const PointCloud same = Samples(box, 0.001, rng);
  const std::vector<FScore> exact = ComputeFScores(same, truth, {0.005, 0.01});
  EXPECT_GT(exact[0].fscore, 0.99);
  EXPECT_GT(exact[1].fscore, 0.99);

  // Half the surface (x > 0): precision stays, recall about halves.
  PointCloud half;
  for (const Eigen::Vector3f& p : same.points) {
    if (p.x() > 0) half.points.push_back(p);
  }
  const FScore partial = ComputeFScores(half, truth, {0.005})[0];
  EXPECT_GT(partial.precision, 0.99);
  EXPECT_NEAR(partial.recall, 0.5, 0.06);

  // Points 2 cm off the surface along the normal are outside a 1 cm threshold.
  PointCloud shifted = same;
  for (Eigen::Vector3f& p : shifted.points) p *= 1.0f + 0.04f / p.cwiseAbs().maxCoeff();
  const FScore off = ComputeFScores(shifted, truth, {0.01})[0];
  EXPECT_LT(off.precision, 0.05);
}

TEST(ComputeFScores, CropDropsOutsidePointsAndEmptyCloudsScoreZero) {
  Rng rng(testing::TestSeed());
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.2, 0.2, 0.2));
  const PointCloud truth = Samples(box, 0.002, rng);
  PointCloud with_far = Samples(box, 0.002, rng);
  for (int i = 0; i < 5000; ++i) with_far.points.emplace_back(5.0f + i * 0.01f, 0.f, 0.f);
  const Eigen::AlignedBox3d crop(Eigen::Vector3d::Constant(-0.2), Eigen::Vector3d::Constant(0.2));
  EXPECT_GT(ComputeFScores(with_far, truth, {0.01}, crop)[0].precision, 0.99);
  EXPECT_LT(ComputeFScores(with_far, truth, {0.01})[0].precision, 0.9);
  EXPECT_EQ(ComputeFScores(PointCloud(), truth, {0.01})[0].fscore, 0.0);
}

}  // namespace
}  // namespace mvf
