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

// A 0.4 m square of the plane z = 0.5 m in front of two cameras at the origin looking along +z: the
// first sees the whole square except where its true depth has a nearer occluder (x < 0), the
// second, moved 0.3 m along x, only the part its 100 x 100 image covers (x > 0.05).
TEST(SurfaceSeenByViews, CountsTheViewsWhoseTrueDepthShowsEachPoint) {
  PointCloud plane;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) plane.points.emplace_back(-0.195f + 0.01f * i, -0.195f + 0.01f * j, 0.5f);
  }
  const Camera camera = Camera::Pinhole(100, 100, 100);
  const std::vector<Camera> cameras = {camera, camera};
  const std::vector<Rigid3d> poses = {Rigid3d(), Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0))};
  cv::Mat occluded(100, 100, CV_32F, cv::Scalar(0.5f));
  occluded.colRange(0, 50).setTo(0.4f);
  const std::vector<cv::Mat> depths = {occluded, cv::Mat(100, 100, CV_32F, cv::Scalar(0.5f))};
  std::size_t left = 0, right_overlap = 0, right = 0;
  for (const Eigen::Vector3f& p : plane.points) {
    left += p.x() < 0;
    right += p.x() > 0;
    // The second camera's image spans x in [0.3 - 0.25, 0.3 + 0.25] at 0.5 m.
    right_overlap += p.x() > 0.05;
  }
  EXPECT_EQ(SurfaceSeenByViews(plane, cameras, poses, depths, 1).size(), right);
  EXPECT_EQ(SurfaceSeenByViews(plane, cameras, poses, depths, 2).size(), right_overlap);
  // A point behind the true depth by more than the tolerance is not seen.
  std::vector<cv::Mat> nearer = {cv::Mat(100, 100, CV_32F, cv::Scalar(0.48f)), depths[1]};
  EXPECT_EQ(SurfaceSeenByViews(plane, cameras, poses, nearer, 1).size(), right_overlap);
  EXPECT_EQ(left, 800u);
}

}  // namespace
}  // namespace mvf
