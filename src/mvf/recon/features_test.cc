#include "mvf/recon/features.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mvf {
namespace {

// A Gaussian blob centred at a sub-pixel position (pixel-centre convention).
cv::Mat Blob(double cx, double cy, double sigma) {
  cv::Mat image(240, 320, CV_8UC3);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const double d2 = (c - cx) * (c - cx) + (r - cy) * (r - cy);
      const uchar v = cv::saturate_cast<uchar>(40 + 180 * std::exp(-d2 / (2 * sigma * sigma)));
      image.at<cv::Vec3b>(r, c) = cv::Vec3b(v, v, v);
    }
  }
  return image;
}

TEST(ExtractFeatures, KeypointsAreUnbiasedInThePixelCentreConvention) {
  for (double sigma : {4.0, 12.0}) {
    double sum_dx = 0, sum_dy = 0;
    int count = 0;
    for (double cx = 100; cx < 101; cx += 0.25) {
      const double cy = 80.5;
      const FrameFeatures features = ExtractFeatures(Blob(cx, cy, sigma), FeatureOptions());
      for (const Eigen::Vector2d& k : features.keypoints) {
        if (std::abs(k.x() - cx) < 2 && std::abs(k.y() - cy) < 2) {
          sum_dx += k.x() - cx;
          sum_dy += k.y() - cy;
          ++count;
        }
      }
    }
    ASSERT_GT(count, 0);
    EXPECT_NEAR(sum_dx / count, 0.0, 0.05) << "sigma " << sigma;
    EXPECT_NEAR(sum_dy / count, 0.0, 0.05) << "sigma " << sigma;
  }
}

TEST(ExtractFeatures, DescriptorsAreSiftsIntegersWithTheirInverseLengths) {
  const cv::Mat image = Blob(150, 100, 5);
  const FeatureOptions options;
  const SiftFeatures sift = DetectSift(image, options.Sift());
  const FrameFeatures features = ExtractFeatures(image, sift, options);
  ASSERT_FALSE(features.keypoints.empty());
  ASSERT_EQ(features.descriptors.type(), CV_16S);
  ASSERT_EQ(features.inverse_norms.size(), features.keypoints.size());
  const std::vector<int> selected = SelectSift(sift, options.Sift());
  for (int k = 0; k < features.descriptors.rows; ++k) {
    cv::Mat original;
    sift.descriptors.row(selected[k]).convertTo(original, CV_16S);
    EXPECT_EQ(cv::norm(features.descriptors.row(k), original, cv::NORM_INF), 0);
    EXPECT_NEAR(cv::norm(features.descriptors.row(k)) * features.inverse_norms[k], 1.0, 1e-6);
  }
}

}  // namespace
}  // namespace mvf
