#include "mvf/synth/camera_path.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

constexpr double kRadToDeg = 180 / M_PI;
const Eigen::Vector2d kTableHalfSize(0.6, 0.4);

// Paths without jitter: every camera looks straight at the target.
CameraPathOptions Exact(const std::string& type) {
  CameraPathOptions options;
  options.type = type;
  options.look_at_jitter = 0;
  options.roll_jitter_deg = 0;
  return options;
}

double ElevationDeg(const Rigid3d& world_from_camera, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = world_from_camera.translation - target;
  return std::asin(d.z() / d.norm()) * kRadToDeg;
}

double AzimuthDeg(const Rigid3d& world_from_camera, const Eigen::Vector3d& target) {
  const Eigen::Vector3d d = world_from_camera.translation - target;
  return std::atan2(d.y(), d.x()) * kRadToDeg;
}

// The turn about the optical axis against a camera at the same place that keeps its x axis level.
double RollDeg(const Rigid3d& world_from_camera, const Eigen::Vector3d& target) {
  const Eigen::Matrix3d level = LookAt(world_from_camera.translation, target, Eigen::Vector3d::UnitZ()).RotationMatrix();
  const Eigen::Matrix3d relative = level.transpose() * world_from_camera.RotationMatrix();
  return std::atan2(relative(1, 0), relative(0, 0)) * kRadToDeg;
}

TEST(GenerateCameraPath, EveryPathLooksAtTheTargetFromItsDistanceRange) {
  const Eigen::Vector3d target(0.1, -0.05, 0.8);
  for (const std::string type : {"arc", "two_heights", "spiral", "lawnmower"}) {
    SCOPED_TRACE(type);
    Rng rng(testing::TestSeed());
    const CameraPathOptions options = Exact(type);
    const std::vector<Rigid3d> path = GenerateCameraPath(options, 40, target, kTableHalfSize, rng);
    ASSERT_EQ(path.size(), 40u);
    for (const Rigid3d& pose : path) {
      const Eigen::Vector3d axis = pose.rotation * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d to_target = target - pose.translation;
      EXPECT_LT((to_target - to_target.dot(axis) * axis).norm(), 1e-9);  // the target on the optical axis
      if (type != "lawnmower") {
        EXPECT_GE(to_target.norm(), options.min_distance - 1e-9);
        EXPECT_LE(to_target.norm(), options.max_distance + 1e-9);
        EXPECT_GE(ElevationDeg(pose, target), options.min_elevation_deg - 1e-6);
        EXPECT_LE(ElevationDeg(pose, target), options.max_elevation_deg + 1e-6);
      }
    }
  }
}

TEST(GenerateCameraPath, TwoHeightsGoesOutHighAndComesBackLow) {
  const Eigen::Vector3d target(0, 0, 0.75);
  Rng rng(testing::TestSeed());
  const CameraPathOptions options = Exact("two_heights");
  const std::vector<Rigid3d> path = GenerateCameraPath(options, 60, target, kTableHalfSize, rng);
  const double mid = 0.5 * (options.min_elevation_deg + options.max_elevation_deg);
  const double amplitude = 0.5 * (options.max_elevation_deg - options.min_elevation_deg);
  for (int i = 0; i < 30; ++i) {
    EXPECT_GE(ElevationDeg(path[i], target), mid + 0.6 * amplitude - 1e-6);
    EXPECT_LE(ElevationDeg(path[59 - i], target), mid - 0.6 * amplitude + 1e-6);
    // Frame i of the upper arc and frame 59 - i of the lower one stand at nearly one azimuth.
    const double step = options.azimuth_span_deg / 29;
    EXPECT_NEAR(std::remainder(AzimuthDeg(path[i], target) - AzimuthDeg(path[59 - i], target), 360.0), 0.0, step + 1e-6);
  }
}

TEST(GenerateCameraPath, SpiralClimbsAndRollsTheWrist) {
  const Eigen::Vector3d target(0, 0, 0.75);
  Rng rng(testing::TestSeed());
  const CameraPathOptions options = Exact("spiral");
  const std::vector<Rigid3d> path = GenerateCameraPath(options, 50, target, kTableHalfSize, rng);
  EXPECT_NEAR(ElevationDeg(path.front(), target), options.min_elevation_deg, 1e-6);
  EXPECT_NEAR(ElevationDeg(path.back(), target), options.max_elevation_deg, 1e-6);
  for (std::size_t i = 1; i < path.size(); ++i) EXPECT_GT(ElevationDeg(path[i], target), ElevationDeg(path[i - 1], target));
  EXPECT_NEAR(RollDeg(path.front(), target), -45, 1e-6);
  EXPECT_NEAR(RollDeg(path.back(), target), 45, 1e-6);
}

TEST(GenerateCameraPath, RoomWalksAroundTheTableAndTurnsToTheWalls) {
  const Eigen::Vector3d target(0.05, 0, 0.75);
  Rng rng(testing::TestSeed());
  CameraPathOptions options = Exact("room");
  options.azimuth_span_deg = 360;
  const std::vector<Rigid3d> path = GenerateCameraPath(options, 101, target, kTableHalfSize, rng);
  double length = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector3d eye = path[i].translation;
    // On the ellipse 0.45 m beyond the edges, at standing height.
    EXPECT_NEAR(std::hypot(eye.x() / 1.05, eye.y() / 0.85), 1.0, 1e-9);
    EXPECT_GE(eye.z(), 1.3 - 1e-9);
    EXPECT_LE(eye.z(), 1.6 + 1e-9);
    if (i > 0) length += (eye - path[i - 1].translation).norm();
    // At 0, 1/2 and 1 of the way the camera looks at the objects; at 1/4 and 3/4 outward, level.
    const Eigen::Vector3d axis = path[i].rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d inward = (target - eye).normalized();
    if (i % 50 == 0) {
      EXPECT_GT(axis.dot(inward), 1 - 1e-9) << i;
    }
    if (i == 25 || i == 75) {
      EXPECT_LT(axis.head<2>().normalized().dot(inward.head<2>().normalized()), -1 + 1e-9) << i;
      EXPECT_NEAR(std::asin(axis.z()) * kRadToDeg, -5, 1e-6) << i;
    }
  }
  EXPECT_NEAR(length, 6.0, 0.1);  // the ellipse's circumference (Ramanujan: 5.99 m)
}

TEST(CameraPathOptions, RefusesAnUnknownPath) {
  CameraPathOptions options;
  options.type = "circle";
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("two_heights"), std::string::npos) << why;
}

}  // namespace
}  // namespace mvf
