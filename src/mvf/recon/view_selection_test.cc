#include "mvf/recon/view_selection.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(SelectKeyframes, KeepsAFrameEveryBaselineAndThinsToTheMaximum) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 31; ++i) poses.push_back(Rigid3d({1, 0, 0, 0}, {0.01 * i, 0, 0}));
  KeyframeOptions options;
  options.min_baseline_m = 0.0299;
  options.max_keyframes = 100;
  EXPECT_EQ(SelectKeyframes(poses, options), (std::vector<int>{0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30}));
  options.max_keyframes = 3;
  EXPECT_EQ(SelectKeyframes(poses, options), (std::vector<int>{0, 15, 30}));
  // A turn in place counts too.
  std::vector<Rigid3d> turning;
  for (int i = 0; i < 5; ++i) {
    turning.push_back(Rigid3d::FromRotationVector({0, 0.1 * i, 0}, {0, 0, 0}));  // 5.7 deg steps
  }
  options.max_keyframes = 100;
  options.min_rotation_deg = 10;
  EXPECT_EQ(SelectKeyframes(turning, options), (std::vector<int>{0, 2, 4}));
}

TEST(SelectSourceViews, PrefersAboutFiveDegreesOfTriangulationAngle) {
  // Points around (0, 0, 0.5) seen by a reference at the origin and by cameras whose rays meet
  // them at 0.5, 5, 12 and 40 degrees.
  std::vector<Rigid3d> poses = {Rigid3d()};
  for (double angle_deg : {0.5, 5.0, 12.0, 40.0}) {
    const double a = angle_deg * M_PI / 180;
    poses.push_back(Rigid3d({1, 0, 0, 0}, {0.5 * std::sin(a), 0, 0.5 - 0.5 * std::cos(a)}));
  }
  SparseVisibility sparse;
  for (int k = 0; k < 50; ++k) {
    sparse.points.emplace_back(0.001f * (k % 7), 0.001f * (k % 5), 0.5f);
    sparse.frames.push_back({0, 1, 2, 3, 4});
  }
  sparse.points.emplace_back(0, 0, 0.6);
  sparse.frames.push_back({1, 2});  // not seen by the reference: no weight
  SourceViewOptions options;
  const std::vector<int> ranked = SelectSourceViews(0, {0, 1, 2, 3, 4}, poses, sparse, options);
  ASSERT_GE(ranked.size(), 2u);
  EXPECT_EQ(ranked[0], 2);
  EXPECT_EQ(ranked[1], 3);
  options.max_source_views = 1;
  EXPECT_EQ(SelectSourceViews(0, {0, 1, 3}, poses, sparse, options), std::vector<int>{3});
}

TEST(DepthRangesFromSparsePoints, AveragesTheNearestThreeAndFarthestTenPercent) {
  const std::vector<Rigid3d> poses = {Rigid3d(), Rigid3d()};
  SparseVisibility sparse;
  for (int k = 1; k <= 100; ++k) {
    sparse.points.emplace_back(0, 0, 0.01f * k);  // depths 0.01 .. 1.00
    sparse.frames.push_back({0});
  }
  const auto ranges = DepthRangesFromSparsePoints(poses, sparse);
  EXPECT_NEAR(ranges[0].first, 0.02, 1e-6);   // mean of 0.01, 0.02, 0.03
  EXPECT_NEAR(ranges[0].second, 0.955, 1e-6);  // mean of 0.91 .. 1.00
  EXPECT_EQ(ranges[1], std::pair(0.0, 0.0));
}

}  // namespace
}  // namespace mvf
