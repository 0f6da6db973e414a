#include "mvf/recon/features.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/util/check.h"

namespace mvf {

bool FeatureOptions::Check(std::string* why) const {
  const bool ok = max_features >= 100 && max_features <= 20000 && contrast_threshold > 0 && contrast_threshold <= 0.2;
  if (!ok && why) *why = "max_features must be in [100, 20000] and contrast_threshold in (0, 0.2]";
  return ok;
}

FrameFeatures ExtractFeatures(const cv::Mat& image, const FeatureOptions& options) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  THROW_CHECK(image.type() == CV_8UC3);
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(gray, cv::noArray(), keypoints, descriptors);
  FrameFeatures features;
  features.descriptors = cv::Mat(static_cast<int>(keypoints.size()), 128, CV_32F);
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    // OpenCV's SIFT doubles the image first (with a pixel-centre-correct resize: doubled x maps
    // to x / 2 - 0.25) but then scales keypoints back by 0.5 alone, so every keypoint comes out
    // 0.25 px right of and below the truth (measured: +0.21 to +0.26 px at every octave). Left
    // in, that bias is a camera rotation of 0.03 deg at f = 610 px, which the hand-eye absorbs.
    constexpr double kOpenCvSiftBias = 0.25;
    features.keypoints.emplace_back(keypoints[k].pt.x - kOpenCvSiftBias, keypoints[k].pt.y - kOpenCvSiftBias);
    cv::Mat row = descriptors.row(static_cast<int>(k));
    cv::normalize(row, features.descriptors.row(static_cast<int>(k)));
    const cv::Vec3b bgr = image.at<cv::Vec3b>(std::clamp(cvRound(keypoints[k].pt.y), 0, image.rows - 1),
                                              std::clamp(cvRound(keypoints[k].pt.x), 0, image.cols - 1));
    features.colors.emplace_back(bgr[2] / 255.f, bgr[1] / 255.f, bgr[0] / 255.f);
  }
  return features;
}

}  // namespace mvf
