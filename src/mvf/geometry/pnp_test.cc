#include "mvf/geometry/pnp.h"

#include <random>

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// 60 points in front of a distorted camera, a fifth of them with pixels thrown 30-80 px away.
TEST(SolvePnpRansac, RecoversThePoseThroughOutliersAndDistortion) {
  Camera camera = Camera::Pinhole(640, 480, 610);
  camera.distortion = {-0.12, 0.05, 0.001, -0.0005, 0.0};
  const Rigid3d camera_from_points(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized())),
                                   {0.05, -0.02, 0.6});
  std::mt19937 rng(testing::TestSeed());
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<cv::Point3f> points;
  std::vector<cv::Point2f> pixels;
  std::vector<bool> outlier;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d p_in_camera(0.25 * unit(rng), 0.2 * unit(rng), 0.5 + 0.2 * unit(rng));
    const Eigen::Vector3d p = camera_from_points.Inverse() * p_in_camera;
    Eigen::Vector2d pixel = camera.Project(p_in_camera);
    outlier.push_back(i % 5 == 0);
    if (outlier.back()) pixel += (30 + 25 * (1 + unit(rng))) * Eigen::Vector2d(unit(rng), unit(rng)).normalized();
    points.emplace_back(p.x(), p.y(), p.z());
    pixels.emplace_back(pixel.x(), pixel.y());
  }
  const std::optional<PnpRansacResult> result = SolvePnpRansac(points, pixels, camera, PnpRansacOptions());
  ASSERT_TRUE(result.has_value());
  EXPECT_THAT(result->camera_from_points, testing::Rigid3dNear(camera_from_points, 1e-3, 1e-5));
  EXPECT_EQ(result->inliers.size(), 48u);
  for (const int i : result->inliers) EXPECT_FALSE(outlier[i]) << i;
  // Fewer correspondences than min_inliers: no pose.
  PnpRansacOptions strict;
  strict.min_inliers = 49;
  EXPECT_FALSE(SolvePnpRansac(points, pixels, camera, strict).has_value());
}

}  // namespace
}  // namespace mvf
