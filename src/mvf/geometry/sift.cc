#include "mvf/geometry/sift.h"

#include <algorithm>
#include <utility>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/util/check.h"

namespace mvf {

namespace {

constexpr int kOctaveLayers = 3;

// The count a request keeps from `available` keypoints.
std::size_t Kept(const SiftRequest& request, std::size_t available) {
  return request.max_features == 0 ? available : std::min<std::size_t>(request.max_features, available);
}

}  // namespace

SiftRequest SiftRequest::Covering(const SiftRequest& other) const {
  THROW_CHECK(CanShare(other));
  SiftRequest both;
  both.max_image_size = max_image_size;
  both.max_features = max_features == 0 || other.max_features == 0 ? 0 : std::max(max_features, other.max_features);
  both.contrast_threshold = std::min(contrast_threshold, other.contrast_threshold);
  return both;
}

bool SiftRequest::Covers(const SiftRequest& other) const {
  // The strongest max_features at a lower threshold hold the strongest other.max_features at a
  // higher one when there are at least as many.
  const bool count = max_features == 0 || (other.max_features != 0 && other.max_features <= max_features);
  return count && contrast_threshold <= other.contrast_threshold && CanShare(other);
}

SiftFeatures DetectSift(const cv::Mat& image, const SiftRequest& request) {
  THROW_CHECK(image.type() == CV_8UC3 || image.type() == CV_8UC1);
  THROW_CHECK(request.max_features >= 0 && request.contrast_threshold > 0 && request.max_image_size >= 0);
  cv::Mat gray = image;
  if (image.type() == CV_8UC3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  // Pixel x of the downscaled image (centres at integers) covers (x + 1/2) * scale - 1/2 of the
  // image, area averaging being symmetric about a pixel's block.
  double scale_x = 1, scale_y = 1;
  const int side = std::max(gray.cols, gray.rows);
  if (request.max_image_size > 0 && side > request.max_image_size) {
    const double factor = static_cast<double>(request.max_image_size) / side;
    cv::Mat small;
    cv::resize(gray, small, cv::Size(std::max(1, cvRound(gray.cols * factor)), std::max(1, cvRound(gray.rows * factor))),
               0, 0, cv::INTER_AREA);
    scale_x = static_cast<double>(gray.cols) / small.cols;
    scale_y = static_cast<double>(gray.rows) / small.rows;
    gray = small;
  }
  const cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(request.max_features, kOctaveLayers, request.contrast_threshold, /*edgeThreshold=*/10,
                       /*sigma=*/1.6, CV_8U);
  SiftFeatures features;
  features.request = request;
  sift->detectAndCompute(gray, cv::noArray(), features.keypoints, features.descriptors);
  // OpenCV 4.6's SIFT doubles the image first (a linear resize: pixel x of the doubled image lies
  // at x / 2 - 1/4 of the image) but maps keypoints back as x / 2: every position is a quarter
  // pixel too far right and down (docs/references.md; recon/features_test measures +0.21 to +0.26
  // px at every octave), a camera rotation of 0.03 deg at f = 610 px.
  for (cv::KeyPoint& keypoint : features.keypoints) {
    keypoint.pt = cv::Point2f(static_cast<float>((keypoint.pt.x - 0.25 + 0.5) * scale_x - 0.5),
                              static_cast<float>((keypoint.pt.y - 0.25 + 0.5) * scale_y - 0.5));
    keypoint.size *= static_cast<float>(0.5 * (scale_x + scale_y));
  }
  return features;
}

std::vector<int> SelectSift(const SiftFeatures& features, const SiftRequest& request) {
  THROW_CHECK(features.request.Covers(request));
  // OpenCV's own test, in its float arithmetic.
  const float threshold = static_cast<float>(request.contrast_threshold);
  std::vector<int> selected;
  for (std::size_t k = 0; k < features.keypoints.size(); ++k) {
    if (features.keypoints[k].response * kOctaveLayers >= threshold) selected.push_back(static_cast<int>(k));
  }
  const std::size_t kept = Kept(request, selected.size());
  if (kept < selected.size()) {
    const auto stronger = [&](int a, int b) { return features.keypoints[a].response > features.keypoints[b].response; };
    std::nth_element(selected.begin(), selected.begin() + kept, selected.end(), stronger);
    selected.resize(kept);
    std::sort(selected.begin(), selected.end());
  }
  return selected;
}

SharedSift::SharedSift(const std::vector<cv::Mat>& images, const SiftRequest& request)
    : images_(&images),
      request_(request),
      once_(new std::once_flag[images.size()]),
      made_(new std::atomic<bool>[images.size()]()),
      features_(images.size()) {}

SharedSift::SharedSift(const SharedSift& whole, std::vector<std::size_t> frames)
    : whole_(&whole), frames_(std::move(frames)), request_(whole.request_) {
  for (const std::size_t frame : frames_) THROW_CHECK(frame < whole.size());
}

const SiftFeatures& SharedSift::Frame(std::size_t frame) const {
  THROW_CHECK(frame < size());
  if (whole_) return whole_->Frame(frames_[frame]);
  std::call_once(once_[frame], [&] {
    features_[frame] = DetectSift((*images_)[frame], request_);
    made_[frame].store(true, std::memory_order_release);
  });
  return features_[frame];
}

const SiftFeatures* SharedSift::IfMade(std::size_t frame) const {
  THROW_CHECK(frame < size());
  if (whole_) return whole_->IfMade(frames_[frame]);
  return made_[frame].load(std::memory_order_acquire) ? &features_[frame] : nullptr;
}

}  // namespace mvf
