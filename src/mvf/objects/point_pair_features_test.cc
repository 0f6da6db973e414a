#include "mvf/objects/point_pair_features.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"

namespace mvf {
namespace {

// Points on the faces of a box of `size` centred at the origin, `step` apart, with outward normals.
void BoxSurface(const Eigen::Vector3d& size, double step, std::vector<Eigen::Vector3f>* points,
                std::vector<Eigen::Vector3f>* normals) {
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (const double sign : {-1.0, 1.0}) {
      for (double a = -size[u] / 2; a <= size[u] / 2 + 1e-9; a += step) {
        for (double b = -size[v] / 2; b <= size[v] / 2 + 1e-9; b += step) {
          Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
          p[axis] = sign * size[axis] / 2;
          p[u] = a;
          p[v] = b;
          n[axis] = sign;
          points->push_back(p.cast<float>());
          normals->push_back(n.cast<float>());
        }
      }
    }
  }
}

// The rotation (deg) and translation (m) between `pose` and `truth`, the nearest over the box's
// symmetries (half turns about its axes).
std::pair<double, double> BoxPoseError(const Rigid3d& pose, const Rigid3d& truth) {
  double best_deg = 1e9, best_m = 1e9;
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d(0, M_PI, 0),
                                      Eigen::Vector3d(0, 0, M_PI)}) {
    const Rigid3d symmetric = truth * Rigid3d::FromRotationVector(axis, Eigen::Vector3d::Zero());
    const Rigid3d delta = symmetric.Inverse() * pose;
    best_deg = std::min(best_deg, delta.RotationVector().norm() * 180 / M_PI);
    best_m = std::min(best_m, (pose.translation - truth.translation).norm());
  }
  return {best_deg, best_m};
}

TEST(PointPairModel, FindsABoxAtItsPoseInItsOwnSurface) {
  const Eigen::Vector3d size(0.06, 0.1, 0.16);
  const ObjectModel model = MakeObjectModel("box", MakeBoxMesh(size), Symmetry::kNone);
  const PointPairModel pairs(model, PointPairOptions());
  EXPECT_NEAR(pairs.Diameter(), size.norm(), 0.01 * size.norm());
  EXPECT_NEAR(pairs.Spacing(), 0.05 * pairs.Diameter(), 1e-9);
  EXPECT_GT(pairs.NumPoints(), 50u);

  const Rigid3d truth = Rigid3d::FromRotationVector({0.3, -0.5, 1.1}, {0.2, -0.1, 0.7});
  std::vector<Eigen::Vector3f> points, normals;
  BoxSurface(size, pairs.Spacing(), &points, &normals);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i] = (truth * points[i].cast<double>()).cast<float>();
    normals[i] = (truth.rotation * normals[i].cast<double>()).cast<float>();
  }
  const std::vector<PosePeak> peaks = pairs.Match(points, normals, 3);
  ASSERT_FALSE(peaks.empty());
  for (std::size_t k = 1; k < peaks.size(); ++k) EXPECT_GE(peaks[k - 1].votes, peaks[k].votes);  // best first
  EXPECT_GT(peaks[0].references, 0);
  // Within the vote's quantisation (6 degree bins, one sample apart), which the shape detector's
  // ICP then refines: 4.8 deg and 2.4 mm here.
  const auto [rotation_deg, translation_m] = BoxPoseError(peaks[0].scene_from_model, truth);
  EXPECT_LT(rotation_deg, 8.0);
  EXPECT_LT(translation_m, pairs.Spacing());
  EXPECT_TRUE(pairs.Match({points[0], points[1]}, {normals[0], normals[1]}, 3).empty());  // too few to vote
}

TEST(VoxelDownsample, AveragesEachCellInTheOrderOfFirstAppearance) {
  const std::vector<Eigen::Vector3f> points = {{0.01f, 0.01f, 0.01f}, {0.51f, 0.01f, 0.01f}, {0.03f, 0.03f, 0.03f},
                                               {0.71f, 0.01f, 0.01f}, {0.79f, 0.01f, 0.01f}};
  const std::vector<Eigen::Vector3f> normals = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<Eigen::Vector3f> out_points, out_normals;
  VoxelDownsample(points, normals, 0.1, &out_points, &out_normals);
  // Cells: [0, 0.1)^3 holds points 0 and 2; 0.5 holds point 1; 0.7 holds 3 and 4, whose normals
  // cancel, so that cell is dropped.
  ASSERT_EQ(out_points.size(), 2u);
  EXPECT_TRUE(out_points[0].isApprox(Eigen::Vector3f(0.02f, 0.02f, 0.02f)));
  EXPECT_TRUE(out_normals[0].isApprox(Eigen::Vector3f(0, 1, 1).normalized()));
  EXPECT_TRUE(out_points[1].isApprox(points[1]));
  EXPECT_TRUE(out_normals[1].isApprox(normals[1]));
}

}  // namespace
}  // namespace mvf
