#include "mvf/recon/features.h"

#include <algorithm>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(FeatureOptions, max_features, contrast_threshold, max_image_size)

bool FeatureOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("max_features", max_features, 100, 20000)
      .InOpenClosed("contrast_threshold", contrast_threshold, 0.0, 0.2)
      .That(max_image_size == 0 || (max_image_size >= 320 && max_image_size <= 16384), "max_image_size", max_image_size,
            "must be 0 or in [320, 16384]");
}

FrameFeatures ExtractFeatures(const cv::Mat& image, const SiftFeatures& sift, const FeatureOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(image.type() == CV_8UC3);
  const std::vector<int> selected = SelectSift(sift, options.Sift());
  FrameFeatures features;
  features.keypoints.reserve(selected.size());
  features.colors.reserve(selected.size());
  features.inverse_norms.reserve(selected.size());
  features.descriptors = cv::Mat(static_cast<int>(selected.size()), 128, CV_16S);
  for (std::size_t k = 0; k < selected.size(); ++k) {
    const cv::KeyPoint& keypoint = sift.keypoints[selected[k]];
    features.keypoints.emplace_back(keypoint.pt.x, keypoint.pt.y);  // unbiased (geometry/sift.h)
    cv::Mat row = features.descriptors.row(static_cast<int>(k));
    sift.descriptors.row(selected[k]).convertTo(row, CV_16S);
    const double norm = cv::norm(row);
    features.inverse_norms.push_back(norm > 0 ? static_cast<float>(1 / norm) : 0.f);
    const cv::Vec3b bgr = image.at<cv::Vec3b>(std::clamp(cvRound(keypoint.pt.y), 0, image.rows - 1),
                                              std::clamp(cvRound(keypoint.pt.x), 0, image.cols - 1));
    features.colors.emplace_back(bgr[2] / 255.f, bgr[1] / 255.f, bgr[0] / 255.f);
  }
  return features;
}

FrameFeatures ExtractFeatures(const cv::Mat& image, const FeatureOptions& options) {
  THROW_CHECK_OPTIONS(options);
  return ExtractFeatures(image, DetectSift(image, options.Sift()), options);
}

}  // namespace mvf
