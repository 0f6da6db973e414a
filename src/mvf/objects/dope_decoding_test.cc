#include "mvf/objects/dope_decoding.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

constexpr int kMapWidth = 80, kMapHeight = 60;  // a 640 x 480 input at stride 8

// Belief and affinity maps as a trained network would give them for objects whose keypoints
// are `keypoints_px` (input pixels): a Gaussian of sigma 2 map pixels at each keypoint, and around
// each corner the unit vector towards its centroid. Keypoints with a negative x are left out.
void MakeMaps(const std::vector<std::array<Eigen::Vector2d, kNumCuboidKeypoints>>& objects, std::vector<cv::Mat>* belief,
              std::vector<cv::Mat>* affinity) {
  const DopeDecodingOptions options;
  belief->assign(kNumCuboidKeypoints, cv::Mat());
  affinity->assign(16, cv::Mat());
  for (cv::Mat& m : *belief) m = cv::Mat::zeros(kMapHeight, kMapWidth, CV_32F);
  for (cv::Mat& m : *affinity) m = cv::Mat::zeros(kMapHeight, kMapWidth, CV_32F);
  for (const auto& keypoints : objects) {
    const Eigen::Vector2d centroid = keypoints[8] / options.output_stride - Eigen::Vector2d::Constant(options.upsampling_offset);
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (keypoints[k].x() < 0) continue;
      const Eigen::Vector2d map = keypoints[k] / options.output_stride - Eigen::Vector2d::Constant(options.upsampling_offset);
      for (int y = 0; y < kMapHeight; ++y) {
        for (int x = 0; x < kMapWidth; ++x) {
          const double d2 = (Eigen::Vector2d(x, y) - map).squaredNorm();
          float& b = (*belief)[k].at<float>(y, x);
          b = std::max(b, static_cast<float>(std::exp(-d2 / (2 * 2.0 * 2.0))));
          if (k < 8 && d2 < 9) {
            const Eigen::Vector2d direction = (centroid - Eigen::Vector2d(x, y)).normalized();
            (*affinity)[2 * k].at<float>(y, x) = static_cast<float>(direction.x());
            (*affinity)[2 * k + 1].at<float>(y, x) = static_cast<float>(direction.y());
          }
        }
      }
    }
  }
}

std::array<Eigen::Vector2d, kNumCuboidKeypoints> Cuboid(const Eigen::Vector2d& centre, double size, Rng& rng) {
  std::array<Eigen::Vector2d, kNumCuboidKeypoints> keypoints;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8 + rng.Uniform(-0.2, 0.2);
    keypoints[k] = centre + size * rng.Uniform(0.7, 1.0) * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  keypoints[8] = centre + Eigen::Vector2d(rng.Uniform(-2, 2), rng.Uniform(-2, 2));
  return keypoints;
}

void ExpectTwoObjectsWithinHalfAPixel(const DopeDecodingOptions& options, Rng& rng) {
  std::array<Eigen::Vector2d, kNumCuboidKeypoints> a = Cuboid({180.3, 200.7}, 90, rng);
  const std::array<Eigen::Vector2d, kNumCuboidKeypoints> b = Cuboid({450.6, 260.2}, 110, rng);
  a[3] = Eigen::Vector2d(-1, -1);  // a corner the network missed: a partial detection
  std::vector<cv::Mat> belief, affinity;
  MakeMaps({a, b}, &belief, &affinity);
  const std::vector<CuboidDetection> detections = DecodeDope(belief, affinity, options);
  ASSERT_EQ(detections.size(), 2u);
  for (const CuboidDetection& d : detections) {
    const auto& truth = (d.keypoints_px[8] - a[8]).norm() < (d.keypoints_px[8] - b[8]).norm() ? a : b;
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (truth[k].x() < 0) {
        EXPECT_FALSE(d.Has(k));
        continue;
      }
      ASSERT_TRUE(d.Has(k)) << "keypoint " << k;
      EXPECT_LT((d.keypoints_px[k] - truth[k]).norm(), 0.5) << "keypoint " << k;
      EXPECT_GT(d.confidence[k], 0.9);
    }
  }
}

TEST(DecodeDope, GaussianRefinementRecoversKeypointsWithinHalfAPixel) {
  Rng rng(testing::TestSeed());
  ExpectTwoObjectsWithinHalfAPixel({}, rng);
}

TEST(DecodeDope, DopeWindowMeanWithTheHopeWindowRecoversKeypointsWithinHalfAPixel) {
  Rng rng(testing::TestSeed());
  DopeDecodingOptions options;
  options.refinement = DopeDecodingOptions::Refinement::kWindowMean;
  options.window = 11;
  ExpectTwoObjectsWithinHalfAPixel(options, rng);
}

TEST(DecodeDope, DropsObjectsWithTooFewKeypoints) {
  Rng rng(testing::TestSeed());
  std::array<Eigen::Vector2d, kNumCuboidKeypoints> a = Cuboid({300, 240}, 100, rng);
  for (int k = 0; k < 6; ++k) a[k] = Eigen::Vector2d(-1, -1);  // two corners and the centroid left
  std::vector<cv::Mat> belief, affinity;
  MakeMaps({a}, &belief, &affinity);
  EXPECT_TRUE(DecodeDope(belief, affinity, {}).empty());
  DopeDecodingOptions options;
  options.min_keypoints = 3;
  EXPECT_EQ(DecodeDope(belief, affinity, options).size(), 1u);
}

}  // namespace
}  // namespace mvf
