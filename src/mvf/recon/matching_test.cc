#include "mvf/recon/matching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "mvf/util/random.h"

namespace mvf {
namespace {

// Two views of random points, with SIFT-like integer descriptors (b's the same as a's plus a
// little noise, its position up to 0.5 px off), and in b, as many unrelated keypoints. Each of the
// first `decoys` points has a twin in b, with the same descriptor as its own in b,
// `decoy_offset_px` across its epipolar line.
struct TwoViews {
  Camera camera = Camera::Pinhole(640, 480, 500);
  Rigid3d world_from_a, world_from_b;
  FrameFeatures a, b;
  int num_points = 0;  // a's keypoint k and b's keypoint k are the same point, for k < num_points
};

void AddKeypoint(FrameFeatures* features, const Eigen::Vector2d& pixel, const cv::Mat& descriptor) {
  features->keypoints.push_back(pixel);
  features->descriptors.push_back(descriptor);
  features->inverse_norms.push_back(static_cast<float>(1 / cv::norm(descriptor)));
  features->colors.emplace_back(0.5f, 0.5f, 0.5f);
}

cv::Mat RandomDescriptor(Rng& rng) {
  cv::Mat descriptor(1, 128, CV_16S);
  for (int d = 0; d < 128; ++d) descriptor.at<std::int16_t>(d) = static_cast<std::int16_t>(rng.UniformInt(0, 120));
  return descriptor;
}

TwoViews MakeTwoViews(int points, int decoys, double decoy_offset_px) {
  TwoViews views;
  Rng rng(7);
  // b moves sideways and forwards, turned a little: the epipole lies off the image, the epipolar
  // lines are neither parallel nor along the rows.
  views.world_from_b = Rigid3d::FromRotationVector(Eigen::Vector3d(0.02, -0.08, 0.05), Eigen::Vector3d(0.12, 0.03, 0.06));
  const Rigid3d b_from_a = views.world_from_b.Inverse() * views.world_from_a;
  const Eigen::Matrix3d essential = Skew(b_from_a.translation) * b_from_a.RotationMatrix();
  std::vector<Eigen::Vector2d> decoy_pixels;
  std::vector<cv::Mat> decoy_descriptors;
  while (views.num_points < points) {
    const Eigen::Vector3d p(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.4, 0.4), rng.Uniform(1.2, 2.0));
    const Eigen::Vector3d in_b = b_from_a * p;
    const Eigen::Vector2d pixel_a = views.camera.Project(p), pixel_b = views.camera.Project(in_b);
    if (!views.camera.InImage(pixel_a) || !views.camera.InImage(pixel_b)) continue;
    const cv::Mat descriptor = RandomDescriptor(rng);
    cv::Mat noisy = descriptor.clone();
    for (int d = 0; d < 128; ++d) noisy.at<std::int16_t>(d) += static_cast<std::int16_t>(rng.UniformInt(-3, 3));
    AddKeypoint(&views.a, pixel_a, descriptor);
    AddKeypoint(&views.b, pixel_b + Eigen::Vector2d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5)), noisy);
    if (views.num_points < decoys) {
      // Across the line: along its normal, in b's pixels (the camera has square pixels).
      const Eigen::Vector3d line = essential * Eigen::Vector3d(p.x() / p.z(), p.y() / p.z(), 1);
      decoy_pixels.push_back(pixel_b + decoy_offset_px * line.head<2>().normalized());
      decoy_descriptors.push_back(noisy);
    }
    ++views.num_points;
  }
  for (int k = 0; k < points; ++k) {
    AddKeypoint(&views.b, Eigen::Vector2d(rng.Uniform(0, 639), rng.Uniform(0, 479)), RandomDescriptor(rng));
  }
  for (std::size_t k = 0; k < decoy_pixels.size(); ++k) AddKeypoint(&views.b, decoy_pixels[k], decoy_descriptors[k]);
  return views;
}

TEST(MatchGuided, FindsTheTrueMatchesInTheBandAndIgnoresTwinsAcrossIt) {
  const TwoViews views = MakeTwoViews(400, 60, 25);
  const MatchingOptions options;
  auto count = [&](double band_px, int* wrong) {
    const auto matches = MatchGuided(views.a, views.b, views.camera, views.camera, views.world_from_a,
                                     views.world_from_b, band_px, options);
    *wrong = static_cast<int>(std::count_if(matches.begin(), matches.end(), [](const auto& m) { return m.first != m.second; }));
    return static_cast<int>(matches.size()) - *wrong;
  };
  int wrong = 0;
  // A 2 px band holds every true match (within 0.71 px of their lines) and none of the twins 25
  // px off.
  EXPECT_EQ(count(2, &wrong), 400);
  EXPECT_EQ(wrong, 0);
  // Without a band, a twin is as close as the point's own match: the ratio test drops both.
  EXPECT_EQ(count(std::numeric_limits<double>::infinity(), &wrong), 340);
  EXPECT_EQ(wrong, 0);
}

TEST(MatchGuided, TheSameMatchesWhicheverFrameComesFirst) {
  const TwoViews views = MakeTwoViews(300, 0, 0);
  const MatchingOptions options;
  const auto forward = MatchGuided(views.a, views.b, views.camera, views.camera, views.world_from_a, views.world_from_b,
                                   2, options);
  const auto backward = MatchGuided(views.b, views.a, views.camera, views.camera, views.world_from_b, views.world_from_a,
                                    2, options);
  std::set<std::pair<int, int>> one(forward.begin(), forward.end()), other;
  for (const auto& [i, j] : backward) other.emplace(j, i);
  EXPECT_EQ(one.size(), 300u);
  EXPECT_EQ(one, other);
}

}  // namespace
}  // namespace mvf
