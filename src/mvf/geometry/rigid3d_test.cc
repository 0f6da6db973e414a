#include "mvf/geometry/rigid3d.h"

#include <gtest/gtest.h>

#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

using testing::MatrixNear;

Rigid3d RandomRigid(Rng& rng) {
  return Rigid3d::FromRotationVector(rng.NormalVector3(1.0), rng.NormalVector3(1.0));
}

TEST(Rigid3d, MatrixRoundTripIsExact) {
  Rng rng(testing::TestSeed());
  for (int i = 0; i < 100; ++i) {
    const Rigid3d a = RandomRigid(rng);
    std::string why;
    const std::optional<Rigid3d> b = Rigid3d::FromMatrix(a.ToMatrix(), 1e-9, &why);
    ASSERT_TRUE(b.has_value()) << why;
    EXPECT_THAT(b->ToMatrix(), MatrixNear(a.ToMatrix(), 1e-12));
  }
}

TEST(Rigid3d, InverseComposesToIdentity) {
  Rng rng(testing::TestSeed());
  for (int i = 0; i < 100; ++i) {
    const Rigid3d a = RandomRigid(rng);
    EXPECT_THAT((a * a.Inverse()).ToMatrix(), MatrixNear(Eigen::Matrix4d::Identity(), 1e-12));
    const Eigen::Vector3d p = rng.NormalVector3(1.0);
    EXPECT_THAT(a.Inverse() * (a * p), MatrixNear(p, 1e-12));
  }
}

TEST(Rigid3d, CompositionMatchesMatrixProduct) {
  Rng rng(testing::TestSeed());
  const Rigid3d a = RandomRigid(rng), b = RandomRigid(rng);
  EXPECT_THAT((a * b).ToMatrix(), MatrixNear(a.ToMatrix() * b.ToMatrix(), 1e-12));
}

TEST(Rigid3d, FromMatrixRejectsNonRigid) {
  std::string why;
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity();
  scaled(0, 0) = 1.1;
  EXPECT_FALSE(Rigid3d::FromMatrix(scaled, 1e-4, &why));
  EXPECT_NE(why.find("orthonormal"), std::string::npos);
  Eigen::Matrix4d reflection = Eigen::Matrix4d::Identity();
  reflection(2, 2) = -1;
  EXPECT_FALSE(Rigid3d::FromMatrix(reflection, 1e-4, &why));
  EXPECT_NE(why.find("determinant"), std::string::npos);
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(0, 3) = std::nan("");
  EXPECT_FALSE(Rigid3d::FromMatrix(nan, 1e-4, &why));
  Eigen::Matrix4d bad_row = Eigen::Matrix4d::Identity();
  bad_row(3, 0) = 1;
  EXPECT_FALSE(Rigid3d::FromMatrix(bad_row, 1e-4, &why));
  EXPECT_NE(why.find("last row"), std::string::npos);
}

TEST(Rigid3d, RotationDistanceOfKnownAngle) {
  const Rigid3d a;
  const Rigid3d b = Rigid3d::FromRotationVector(Eigen::Vector3d(0, 0, 0.3 * M_PI / 180), {1, 2, 3});
  EXPECT_NEAR(RotationDistanceDeg(a, b), 0.3, 1e-9);
}

// d(Exp(phi) x) / d phi = -Exp(phi) Skew(x) J_r(phi), against central differences, for rotations
// of 2 rad, 0.02 rad and 1e-6 rad (the series).
TEST(RightJacobianSO3, GivesTheDerivativeOfARotatedPoint) {
  const Eigen::Vector3d x(0.3, -0.7, 1.1);
  for (const double size : {2.0, 0.02, 1e-6}) {
    const Eigen::Vector3d phi = size * Eigen::Vector3d(0.6, -0.48, 0.64);
    const Eigen::Matrix3d rotation = Rigid3d::FromRotationVector(phi, Eigen::Vector3d::Zero()).RotationMatrix();
    const Eigen::Matrix3d analytic = -rotation * Skew(x) * RightJacobianSO3(phi);
    Eigen::Matrix3d numeric;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d step = 1e-6 * Eigen::Vector3d::Unit(k);
      numeric.col(k) = (Rigid3d::FromRotationVector(phi + step, Eigen::Vector3d::Zero()) * x -
                        Rigid3d::FromRotationVector(phi - step, Eigen::Vector3d::Zero()) * x) / 2e-6;
    }
    EXPECT_THAT(analytic, MatrixNear(numeric, 1e-8)) << size;
  }
  EXPECT_THAT(Skew(Eigen::Vector3d(1, 2, 3)) * x, MatrixNear(Eigen::Vector3d(1, 2, 3).cross(x), 1e-15));
}

TEST(LookAt, OpticalAxisPointsAtTargetAndImageYPointsDown) {
  const Eigen::Vector3d eye(0.5, -0.4, 1.2), target(0, 0, 0.75);
  const Rigid3d world_from_camera = LookAt(eye, target, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d target_in_camera = world_from_camera.Inverse() * target;
  EXPECT_NEAR(target_in_camera.x(), 0, 1e-12);
  EXPECT_NEAR(target_in_camera.y(), 0, 1e-12);
  EXPECT_GT(target_in_camera.z(), 0);
  // Image y (down) has a negative world z component.
  EXPECT_LT(world_from_camera.RotationMatrix().col(1).z(), 0);
}

}  // namespace
}  // namespace mvf
