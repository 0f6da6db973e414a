#include "mvf/shapes/primitive_fitting.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A table z = 0 with the world's axes.
TablePlane FlatTable() {
  TablePlane table;
  table.plane = Eigen::Vector4d(0, 0, 1, 0);
  table.hull = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  return table;
}

// Noisy surface samples of a solid without its resting face (z = 0).
void Sample(const Primitive& shape, double noise, Rng& rng, std::vector<Eigen::Vector3d>* points,
            std::vector<Eigen::Vector3d>* normals) {
  const SurfaceSamples samples = SampleSurface(shape.ToMesh(), 0.003, rng);
  for (std::size_t k = 0; k < samples.points.size(); ++k) {
    if (samples.points[k].z() < 1e-4) continue;
    points->push_back(samples.points[k].cast<double>() + rng.NormalVector3(noise));
    // Normals as estimated from noisy depth: a few degrees off.
    normals->push_back((samples.normals[k].cast<double>() + rng.NormalVector3(0.05)).normalized());
  }
}

TEST(FitCylinder, UprightRadiusAndHeightWithin5Percent) {
  Rng rng(testing::TestSeed());
  const Primitive truth = Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.1, -0.05, 0.06}), 0.035, 0.12);
  std::vector<Eigen::Vector3d> points, normals;
  Sample(truth, 0.001, rng, &points, &normals);
  const std::optional<PrimitiveFit> fit = FitCylinder(points, normals, FlatTable(), {});
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->shape.radius(), 0.035, 0.05 * 0.035);
  EXPECT_NEAR(fit->shape.height(), 0.12, 0.05 * 0.12);
  EXPECT_LT((fit->shape.world_from_shape.translation - truth.world_from_shape.translation).norm(), 0.003);
  EXPECT_GT(fit->inlier_ratio, 0.95);
}

TEST(FitCylinder, LyingAxisRadiusAndLength) {
  Rng rng(testing::TestSeed());
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const Primitive truth = Primitive::Cylinder(Rigid3d(lying, {0, 0.02, 0.03}), 0.03, 0.16);
  std::vector<Eigen::Vector3d> points, normals;
  Sample(truth, 0.001, rng, &points, &normals);
  const std::optional<PrimitiveFit> fit = FitCylinder(points, normals, FlatTable(), {});
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->shape.radius(), 0.03, 0.05 * 0.03);
  EXPECT_NEAR(fit->shape.height(), 0.16, 0.05 * 0.16);
  const Eigen::Vector3d axis = fit->shape.world_from_shape.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d true_axis = lying * Eigen::Vector3d::UnitZ();
  EXPECT_GT(std::abs(axis.dot(true_axis)), std::cos(3 * M_PI / 180));
  EXPECT_LT((fit->shape.world_from_shape.translation - truth.world_from_shape.translation).norm(), 0.004);
}

TEST(FitCuboid, SizeWithin5PercentAndYaw) {
  Rng rng(testing::TestSeed());
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Primitive truth = Primitive::Cuboid(Rigid3d(yaw, {-0.1, 0.1, 0.045}), {0.12, 0.07, 0.09});
  std::vector<Eigen::Vector3d> points, normals;
  Sample(truth, 0.001, rng, &points, &normals);
  const std::optional<PrimitiveFit> fit = FitCuboid(points, normals, FlatTable(), {});
  ASSERT_TRUE(fit);
  // The fitted frame may swap x and y (yaw modulo 90 degrees).
  Eigen::Vector3d size = fit->shape.size;
  if (size.x() < size.y()) std::swap(size.x(), size.y());
  EXPECT_NEAR(size.x(), 0.12, 0.05 * 0.12);
  EXPECT_NEAR(size.y(), 0.07, 0.05 * 0.07);
  EXPECT_NEAR(size.z(), 0.09, 0.05 * 0.09);
  EXPECT_LT((fit->shape.world_from_shape.translation - truth.world_from_shape.translation).norm(), 0.003);
  EXPECT_GT(fit->inlier_ratio, 0.95);
  EXPECT_NEAR((fit->shape.world_from_shape.rotation * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-9);  // upright
}

// A box tipped 15 deg onto an edge, its downward faces unseen: the tilted fit finds its axes and
// size; an upright box stays upright.
TEST(FitCuboid, ABoxTippedOntoAnEdgeKeepsItsTilt) {
  Rng rng(testing::TestSeed());
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(15 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  const Eigen::Vector3d size(0.06, 0.12, 0.1);
  const double lift = 0.5 * rotation.row(2).cwiseAbs().dot(size);
  const Primitive truth = Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(rotation), {0.05, 0.0, lift}), size);
  std::vector<Eigen::Vector3d> all_points, all_normals, points, normals;
  Sample(truth, 0.001, rng, &all_points, &all_normals);
  for (std::size_t k = 0; k < all_points.size(); ++k) {
    if (all_normals[k].z() < -0.3) continue;
    points.push_back(all_points[k]);
    normals.push_back(all_normals[k]);
  }
  const std::optional<PrimitiveFit> fit = FitCuboid(points, normals, FlatTable(), {});
  ASSERT_TRUE(fit);
  // Each true axis has a fitted one within 3 deg, with the same extent within 5 mm.
  const Eigen::Matrix3d fitted = fit->shape.world_from_shape.RotationMatrix();
  for (int k = 0; k < 3; ++k) {
    int match = 0;
    (fitted.transpose() * rotation.col(k)).cwiseAbs().maxCoeff(&match);
    EXPECT_GT(std::abs(fitted.col(match).dot(rotation.col(k))), std::cos(3 * M_PI / 180)) << k;
    EXPECT_NEAR(fit->shape.size[match], size[k], 0.005) << k;
  }
  EXPECT_GT(fit->inlier_ratio, 0.9);

  PrimitiveFitOptions upright_only;
  upright_only.cuboid_min_tilt_deg = 90;
  const std::optional<PrimitiveFit> upright = FitCuboid(points, normals, FlatTable(), upright_only);
  ASSERT_TRUE(upright);
  EXPECT_LT(upright->inlier_ratio, fit->inlier_ratio - 0.05);
  EXPECT_NEAR((upright->shape.world_from_shape.rotation * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-9);
}

TEST(FitPrimitive, NoiseBlobExplainsFewPoints) {
  Rng rng(testing::TestSeed());
  std::vector<Eigen::Vector3d> points, normals;
  for (int i = 0; i < 400; ++i) {
    points.push_back(Eigen::Vector3d(0, 0, 0.05) + rng.NormalVector3(0.02));
    normals.push_back(rng.NormalVector3(1).normalized());
  }
  for (Primitive::Type type : {Primitive::Type::kCuboid, Primitive::Type::kCylinder}) {
    const std::optional<PrimitiveFit> fit = FitPrimitive(type, points, normals, FlatTable(), {});
    if (fit) {
      EXPECT_LT(fit->inlier_ratio, 0.5) << PrimitiveTypeName(type);
    }
  }
}

// A thin lying cylinder and the box around it: within 5 mm of the box's faces lie most of the
// cylinder's points, but their normals agree with the box's only near the faces' middles.
TEST(NormalConsistentShare, TellsACylinderFromTheBoxAroundIt) {
  Rng rng(testing::TestSeed());
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  const Primitive cylinder = Primitive::Cylinder(Rigid3d(lying, {0, 0, 0.024}), 0.024, 0.13);
  const Primitive box = Primitive::Cuboid(Rigid3d(lying, {0, 0, 0.024}), {0.044, 0.044, 0.13});
  std::vector<Eigen::Vector3d> points, normals;
  Sample(cylinder, 0.0005, rng, &points, &normals);
  const double min_cos = std::cos(25 * M_PI / 180);
  EXPECT_GT(SurfaceInliers(box, points, 0.005).first, 0.85);
  EXPECT_GT(NormalConsistentShare(cylinder, points, normals, 0.005, min_cos), 0.97);
  EXPECT_LT(NormalConsistentShare(box, points, normals, 0.005, min_cos), 0.7);
  // Every normal within 180 degrees: the plain inlier ratio.
  EXPECT_DOUBLE_EQ(NormalConsistentShare(box, points, normals, 0.005, -1), SurfaceInliers(box, points, 0.005).first);
}

}  // namespace
}  // namespace mvf
