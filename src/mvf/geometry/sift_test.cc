#include "mvf/geometry/sift.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

namespace mvf {
namespace {

// A seeded clutter of blurred discs and boxes of every contrast: many SIFT extrema of spread
// responses.
cv::Mat Clutter(std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat image(360, 480, CV_8UC3, cv::Scalar(120, 120, 120));
  for (int i = 0; i < 400; ++i) {
    const cv::Point centre(rng.uniform(0, image.cols), rng.uniform(0, image.rows));
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    if (i % 2 == 0) {
      cv::circle(image, centre, rng.uniform(2, 14), colour, cv::FILLED, cv::LINE_AA);
    } else {
      cv::rectangle(image, centre, centre + cv::Point(rng.uniform(3, 20), rng.uniform(3, 20)), colour, cv::FILLED);
    }
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

// For each of `own`'s keypoints, the index of the same keypoint (position, size, orientation)
// among `selected` (indices into `shared`), or -1.
std::vector<int> Correspondence(const SiftFeatures& own, const SiftFeatures& shared, const std::vector<int>& selected) {
  std::vector<int> same(own.keypoints.size(), -1);
  for (std::size_t k = 0; k < own.keypoints.size(); ++k) {
    const cv::KeyPoint& a = own.keypoints[k];
    for (int s : selected) {
      const cv::KeyPoint& b = shared.keypoints[s];
      if (std::abs(b.pt.x - a.pt.x) < 1e-3f && std::abs(b.pt.y - a.pt.y) < 1e-3f && std::abs(b.angle - a.angle) < 1e-2f &&
          std::abs(b.size - a.size) < 1e-3f) {
        same[k] = s;
        break;
      }
    }
  }
  return same;
}

// Gaussian blobs (sigma 4 and 8 px) at known sub-pixel centres: SIFT finds each where it is, in
// the image's own pixel coordinates (OpenCV's own positions are a quarter pixel off, sift.cc).
TEST(DetectSift, FindsBlobsWhereTheyAreAtEverySize) {
  for (const auto& [size, sigma] : {std::pair(cv::Size(640, 480), 4.0), std::pair(cv::Size(1280, 720), 4.0),
                                    std::pair(cv::Size(640, 480), 8.0), std::pair(cv::Size(1280, 720), 8.0)}) {
    std::vector<cv::Point2f> centres;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 4; ++j) {
        centres.emplace_back(size.width * (i + 0.5f) / 6 + 0.17f * j, size.height * (j + 0.5f) / 4 + 0.13f * i);
      }
    }
    cv::Mat image(size, CV_8UC1);
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        double value = 40;
        for (const cv::Point2f& c : centres) {
          const double r2 = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
          if (r2 < 25 * sigma * sigma) value += 180 * std::exp(-r2 / (2 * sigma * sigma));
        }
        image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(value);
      }
    }
    const SiftFeatures features = DetectSift(image, SiftRequest{0, 0.01});
    int found = 0;
    for (const cv::Point2f& c : centres) {
      double nearest = 1e9;
      for (const cv::KeyPoint& k : features.keypoints) nearest = std::min(nearest, cv::norm(k.pt - c));
      if (nearest > 2) continue;
      ++found;
      EXPECT_LT(nearest, 0.15) << size << " sigma " << sigma << " " << c;
    }
    EXPECT_GE(found, 22) << size << " sigma " << sigma;
  }
}

TEST(SiftRequest, CoveringHoldsBothAndCoversMeansAsMuch) {
  const SiftRequest matching{3000, 0.008}, detector{4000, 0.01};
  const SiftRequest both = matching.Covering(detector);
  EXPECT_EQ(both.max_features, 4000);
  EXPECT_DOUBLE_EQ(both.contrast_threshold, 0.008);
  EXPECT_TRUE(both.Covers(matching));
  EXPECT_TRUE(both.Covers(detector));
  EXPECT_FALSE(matching.Covers(detector));  // too few
  EXPECT_FALSE(detector.Covers(matching));  // threshold too high
  const SiftRequest all{0, 0.008}, capped{5000, 0.008}, all_strong{0, 0.02};
  EXPECT_TRUE(all.Covers(all_strong));
  EXPECT_FALSE(capped.Covers(all_strong));  // a cap cannot hold "all"
  // A pass on downscaled images holds another size's for no request.
  const SiftRequest downscaled{0, 0.008, 960};
  EXPECT_FALSE(downscaled.CanShare(all));
  EXPECT_FALSE(downscaled.Covers(all_strong));
  EXPECT_FALSE(all.Covers(downscaled));
  EXPECT_TRUE(downscaled.Covers(SiftRequest{4000, 0.01, 960}));
}

// A Gaussian blob of `sigma` at (cx, cy) (pixel-centre convention) on a `width` x `height` grey
// image.
cv::Mat Blob(int width, int height, double cx, double cy, double sigma) {
  cv::Mat image(height, width, CV_8UC1);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const double d2 = (c - cx) * (c - cx) + (r - cy) * (r - cy);
      image.at<uchar>(r, c) = cv::saturate_cast<uchar>(40 + 180 * std::exp(-d2 / (2 * sigma * sigma)));
    }
  }
  return image;
}

// Downscaled for the pass, the keypoints come back in the image's own pixels, unbiased, with
// their sizes scaled; an image within the size is passed as it is.
TEST(DetectSift, DownscaledPassesMapBackToTheImagesPixels) {
  double sum_dx = 0, sum_dy = 0;
  int count = 0;
  for (double cx = 600; cx < 601; cx += 0.25) {
    const double cy = 400.5;
    const cv::Mat image = Blob(1280, 960, cx, cy, 16);
    const SiftFeatures full = DetectSift(image, {0, 0.008});
    const SiftFeatures half = DetectSift(image, {0, 0.008, 640});
    double full_size = 0, half_size = 0;
    for (const cv::KeyPoint& k : full.keypoints) {
      if (std::abs(k.pt.x - cx) < 2 && std::abs(k.pt.y - cy) < 2) full_size = std::max(full_size, double(k.size));
    }
    for (const cv::KeyPoint& k : half.keypoints) {
      if (std::abs(k.pt.x - cx) < 2 && std::abs(k.pt.y - cy) < 2) {
        sum_dx += k.pt.x - cx;
        sum_dy += k.pt.y - cy;
        ++count;
        half_size = std::max(half_size, double(k.size));
      }
    }
    EXPECT_NEAR(half_size, full_size, 0.1 * full_size);
  }
  ASSERT_GT(count, 0);
  EXPECT_NEAR(sum_dx / count, 0.0, 0.1);
  EXPECT_NEAR(sum_dy / count, 0.0, 0.1);
  // 640x480 under a limit of 960: the same pass as without one.
  const cv::Mat small = Blob(640, 480, 300.3, 200.7, 8);
  const SiftFeatures limited = DetectSift(small, {0, 0.008, 960}), unlimited = DetectSift(small, {0, 0.008});
  ASSERT_EQ(limited.keypoints.size(), unlimited.keypoints.size());
  for (std::size_t k = 0; k < limited.keypoints.size(); ++k) {
    EXPECT_EQ(limited.keypoints[k].pt, unlimited.keypoints[k].pt);
    EXPECT_EQ(limited.keypoints[k].size, unlimited.keypoints[k].size);
  }
}

// What a stage selects from a shared pass is what its own pass gives: the same keypoints, the
// same descriptors, under both a count cap and a contrast threshold.
TEST(SelectSift, GivesWhatAPassOfItsOwnGives) {
  const cv::Mat image = Clutter(7);
  const SiftRequest capped{300, 0.008}, thresholded{0, 0.03};
  const SiftFeatures shared = DetectSift(image, capped.Covering(thresholded));
  ASSERT_GT(shared.keypoints.size(), 600u);
  for (const SiftRequest& request : {capped, thresholded}) {
    const SiftFeatures own = DetectSift(image, request);
    const std::vector<int> selected = SelectSift(shared, request);
    EXPECT_NEAR(static_cast<double>(selected.size()), static_cast<double>(own.keypoints.size()), 0.01 * own.keypoints.size() + 1)
        << request.max_features << " " << request.contrast_threshold;
    const std::vector<int> same = Correspondence(own, shared, selected);
    int found = 0;
    for (std::size_t k = 0; k < same.size(); ++k) {
      if (same[k] < 0) continue;
      ++found;
      // A keypoint's descriptor does not depend on the pass it came from.
      EXPECT_EQ(cv::norm(own.descriptors.row(static_cast<int>(k)), shared.descriptors.row(same[k]), cv::NORM_L1), 0);
    }
    EXPECT_GT(found, 0.98 * own.keypoints.size()) << request.max_features << " " << request.contrast_threshold;
  }
  const SiftFeatures own = DetectSift(image, capped);
  EXPECT_THROW(SelectSift(own, thresholded), std::invalid_argument);
}

TEST(SharedSift, MakesEachFramesPassOnceForParallelCallers) {
  const std::vector<cv::Mat> images = {Clutter(1), Clutter(2), Clutter(3)};
  const SharedSift shared(images, {500, 0.01});
  std::vector<const SiftFeatures*> first(images.size());
  tbb::parallel_for(std::size_t{0}, std::size_t{12}, [&](std::size_t i) {
    const SiftFeatures* features = &shared.Frame(i % images.size());
    if (i < images.size()) first[i] = features;
  });
  for (std::size_t f = 0; f < images.size(); ++f) {
    EXPECT_EQ(&shared.Frame(f), first[f]);
    EXPECT_EQ(shared.Frame(f).keypoints.size(), DetectSift(images[f], {500, 0.01}).keypoints.size());
  }
  EXPECT_THROW(shared.Frame(3), std::invalid_argument);
}

}  // namespace
}  // namespace mvf
