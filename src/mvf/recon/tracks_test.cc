#include "mvf/recon/tracks.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace mvf {
namespace {

TEST(BuildTracks, JoinsChainedMatchesAndDropsAFrameSeenTwice) {
  // Frame 0's keypoint 3 matches 1:5, which matches 2:7: one track over three frames. Frame 0's
  // keypoint 1 matches 1:2, which also matches 0:4: frame 0 appears twice in that component, so
  // its observations go and frame 1's alone remain (no track). 2:0 - 1:9 is a track of two.
  const std::vector<PairMatches> pairs = {{0, 1, {{3, 5}, {1, 2}, {4, 2}}}, {1, 2, {{5, 7}, {9, 0}}}};
  std::vector<Track> tracks = BuildTracks(pairs, {6, 10, 8});
  ASSERT_EQ(tracks.size(), 2u);
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.observations.size() > b.observations.size(); });
  ASSERT_EQ(tracks[0].observations.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(tracks[0].observations[i].frame, i);  // sorted by frame
    EXPECT_EQ(tracks[0].observations[i].keypoint, std::vector<int>({3, 5, 7})[i]);
  }
  ASSERT_EQ(tracks[1].observations.size(), 2u);
  EXPECT_EQ(tracks[1].observations[0].frame, 1);
  EXPECT_EQ(tracks[1].observations[0].keypoint, 9);
  EXPECT_EQ(tracks[1].observations[1].keypoint, 0);
  EXPECT_TRUE(BuildTracks({}, {4, 4}).empty());
}

class TriangulateTrackTest : public ::testing::Test {
 protected:
  TriangulateTrackTest() : camera_(Camera::Pinhole(640, 480, 500)) {
    for (const double x : {-0.3, 0.0, 0.3}) {
      world_from_cameras_.push_back(LookAt({x, -1.0, 0.5}, {0, 0, 0}, Eigen::Vector3d::UnitZ()));
      cameras_.push_back(&camera_);
    }
  }
  std::vector<Eigen::Vector2d> Pixels(const Eigen::Vector3d& point) const {
    std::vector<Eigen::Vector2d> pixels;
    for (const Rigid3d& pose : world_from_cameras_) pixels.push_back(camera_.Project(pose.Inverse() * point));
    return pixels;
  }
  Camera camera_;
  std::vector<const Camera*> cameras_;
  std::vector<Rigid3d> world_from_cameras_;
};

TEST_F(TriangulateTrackTest, IntersectsTheRaysAndDropsAnObservationThatDoesNotReproject) {
  const Eigen::Vector3d point(0.05, 0.1, 0.02);
  std::optional<TriangulatedPoint> exact = TriangulateTrack(Pixels(point), cameras_, world_from_cameras_, {});
  ASSERT_TRUE(exact);
  EXPECT_LT((exact->point - point).norm(), 1e-9);
  EXPECT_EQ(exact->inliers, std::vector<bool>({true, true, true}));

  std::vector<Eigen::Vector2d> pixels = Pixels(point);
  pixels[2] += Eigen::Vector2d(40, -25);  // a wrong match, far beyond 12 px
  std::optional<TriangulatedPoint> robust = TriangulateTrack(pixels, cameras_, world_from_cameras_, {});
  ASSERT_TRUE(robust);
  EXPECT_LT((robust->point - point).norm(), 1e-9);  // from the other two alone
  EXPECT_EQ(robust->inliers, std::vector<bool>({true, true, false}));
}

TEST_F(TriangulateTrackTest, RefusesParallelRaysAndPointsBehindACamera) {
  TriangulationOptions options;
  options.min_angle_deg = 45;  // the three cameras' rays meet at under 35 degrees
  EXPECT_FALSE(TriangulateTrack(Pixels({0, 0, 0}), cameras_, world_from_cameras_, options));
  // Two cameras on one line of sight: rays at 0 degrees.
  const std::vector<Rigid3d> aligned = {LookAt({0, -1, 0}, {0, 0, 0}, Eigen::Vector3d::UnitZ()),
                                        LookAt({0, -2, 0}, {0, 0, 0}, Eigen::Vector3d::UnitZ())};
  const std::vector<Eigen::Vector2d> centre(2, Eigen::Vector2d(camera_.cx, camera_.cy));
  EXPECT_FALSE(TriangulateTrack(centre, {&camera_, &camera_}, aligned, {}));
  // A point behind the cameras projects to pixels whose rays meet behind them.
  const Eigen::Vector3d behind(0.0, -3.0, 1.5);
  std::vector<Eigen::Vector2d> pixels;
  for (const Rigid3d& pose : world_from_cameras_) {
    const Eigen::Vector3d p = pose.Inverse() * behind;
    pixels.push_back(camera_.NormalizedToPixel(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z())));
  }
  EXPECT_FALSE(TriangulateTrack(pixels, cameras_, world_from_cameras_, {}));
  // One observation is the caller's bug, not a track.
  EXPECT_ANY_THROW(TriangulateTrack({Pixels({0, 0, 0})[0]}, {cameras_[0]}, {world_from_cameras_[0]}, {}));
}

}  // namespace
}  // namespace mvf
