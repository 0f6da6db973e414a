#include "mvf/geometry/camera.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

Camera RealSenseLike() {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 610;
  camera.fy = 611;
  camera.cx = 321.5;
  camera.cy = 238.2;
  return camera;
}

TEST(Camera, ProjectUnprojectRoundTripWithDistortion) {
  Camera camera = RealSenseLike();
  camera.distortion = {0.1, -0.2, 0.001, -0.002, 0.05};
  Rng rng(testing::TestSeed());
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d pixel(rng.Uniform(0, 639), rng.Uniform(0, 479));
    const double depth = rng.Uniform(0.3, 2.0);
    const Eigen::Vector3d p = camera.PixelToRay(pixel) * depth;
    EXPECT_THAT(camera.Project(p), testing::MatrixNear(pixel, 1e-8));
  }
}

TEST(Camera, DistortionJacobianMatchesCentralDifferences) {
  Camera camera = RealSenseLike();
  camera.distortion = {0.1, -0.2, 0.001, -0.002, 0.05};
  Rng rng(testing::TestSeed());
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d n(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.45, 0.45));
    Eigen::Matrix2d jacobian;
    EXPECT_THAT(camera.NormalizedToPixel(n, &jacobian), testing::MatrixNear(camera.NormalizedToPixel(n), 0.0));
    Eigen::Matrix2d numeric;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d step = 1e-6 * Eigen::Vector2d::Unit(k);
      numeric.col(k) = (camera.NormalizedToPixel(n + step) - camera.NormalizedToPixel(n - step)) / 2e-6;
    }
    EXPECT_THAT(jacobian, testing::MatrixNear(numeric, 1e-5));  // pixels per unit of n: ~600
  }
}

TEST(Camera, PrincipalPointProjectsOnAxis) {
  const Camera camera = RealSenseLike();
  EXPECT_THAT(camera.Project(Eigen::Vector3d(0, 0, 2)),
              testing::MatrixNear(Eigen::Vector2d(camera.cx, camera.cy), 1e-12));
}

TEST(Camera, CheckRejectsBadIntrinsics) {
  Camera camera = RealSenseLike();
  std::string why;
  EXPECT_TRUE(camera.Check(&why));
  camera.fx = -1;
  EXPECT_FALSE(camera.Check(&why));
  EXPECT_NE(why.find("fx"), std::string::npos);
  camera = RealSenseLike();
  camera.width = 0;
  EXPECT_FALSE(camera.Check(&why));
}

}  // namespace
}  // namespace mvf
