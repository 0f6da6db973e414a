#include "mvf/ros/tf_buffer.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

RosTransform Edge(const std::string& parent, const std::string& child, RosTimeNs stamp_ns, const Rigid3d& parent_from_child) {
  RosTransform transform;
  transform.header = {stamp_ns, parent};
  transform.child_frame_id = child;
  transform.parent_from_child = parent_from_child;
  return transform;
}

Rigid3d Pose(double angle_z, double x) {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle_z, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(x, 0.5 * x, 1));
}

std::string ErrorOf(const TfBuffer& tf, const std::string& target, const std::string& source, RosTimeNs stamp) {
  try {
    tf.Lookup(target, source, stamp);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(TfBuffer, InterpolatesMovingEdgesAndComposesThroughTheCommonAncestor) {
  TfBuffer tf;
  const Rigid3d world_from_base = Pose(0.3, 0.2);
  const Rigid3d wrist_from_camera = Pose(-1.0, 0.05);
  tf.Add(Edge("world", "base", 0, world_from_base), true);
  tf.Add(Edge("wrist", "camera", 0, wrist_from_camera), true);
  // Samples out of order: the buffer sorts them.
  tf.Add(Edge("base", "wrist", 2000, Pose(0.4, 2.0)), false);
  tf.Add(Edge("base", "wrist", 1000, Pose(0.2, 1.0)), false);
  tf.Add(Edge("world", "table", 0, Pose(0.0, 3.0)), true);

  const TfLookup mid = tf.Lookup("world", "camera", 1250);
  const Rigid3d expected = world_from_base * Pose(0.25, 1.25) * wrist_from_camera;
  EXPECT_LT((mid.target_from_source.translation - expected.translation).norm(), 1e-12);
  EXPECT_LT(mid.target_from_source.rotation.angularDistance(expected.rotation), 1e-12);
  EXPECT_NEAR(mid.largest_gap_s, 1e-6, 1e-18);

  // A sample hit exactly is no interpolation; a lookup between siblings goes through world.
  EXPECT_EQ(tf.Lookup("world", "camera", 1000).largest_gap_s, 0);
  const Rigid3d table_from_camera = tf.Lookup("table", "camera", 2000).target_from_source;
  const Rigid3d direct = Pose(0.0, 3.0).Inverse() * world_from_base * Pose(0.4, 2.0) * wrist_from_camera;
  EXPECT_LT((table_from_camera.translation - direct.translation).norm(), 1e-12);
  EXPECT_EQ(tf.Root("camera"), "world");
  EXPECT_EQ(tf.Root("/camera"), "world");  // ROS 1's leading slash names the same frame
  EXPECT_EQ(tf.EdgeCount(), 4u);
  EXPECT_EQ(tf.MovingEdgeCount(), 1u);
}

TEST(TfBuffer, NeverExtrapolatesAndNamesWhatIsMissing) {
  TfBuffer tf;
  tf.Add(Edge("base", "wrist", 1000000000, Pose(0, 0)), false);
  tf.Add(Edge("base", "wrist", 2000000000, Pose(0, 1)), false);
  tf.Add(Edge("odom", "imu", 0, Pose(0, 0)), true);
  EXPECT_NE(ErrorOf(tf, "base", "wrist", 2500000000).find("stamp 2.500000000 s is outside the TF samples of 'base' -> 'wrist' "
                                                           "[1.000000000, 2.000000000] s"),
            std::string::npos);
  EXPECT_NE(ErrorOf(tf, "base", "camera", 1500000000).find("frame 'camera' is not in TF"), std::string::npos);
  EXPECT_NE(ErrorOf(tf, "odom", "wrist", 1500000000).find("TF does not connect 'odom' (tree of 'odom') and 'wrist' (tree of 'base')"),
            std::string::npos);
}

TEST(TfBuffer, RejectsASecondParentAndKeepsTheLatestStaticTransform) {
  TfBuffer tf;
  tf.Add(Edge("a", "b", 0, Pose(0, 1)), true);
  tf.Add(Edge("a", "b", 5, Pose(0, 2)), true);  // a latched republish: the later one wins
  tf.Add(Edge("a", "b", 3, Pose(0, 3)), true);  // an older one does not
  EXPECT_NEAR(tf.Lookup("a", "b", 100).target_from_source.translation.x(), 2, 1e-15);
  EXPECT_THROW(tf.Add(Edge("c", "b", 0, Pose(0, 0)), true), std::runtime_error);
  EXPECT_THROW(tf.Add(Edge("a", "b", 0, Pose(0, 0)), false), std::runtime_error);
}

}  // namespace
}  // namespace mvf
