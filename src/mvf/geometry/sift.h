// SIFT features (OpenCV) of an image, detected once for every stage that uses them. Level 1's
// matching and Level 3's textured-model detector ask for different counts and contrast
// thresholds; one pass at the most permissive of both holds the keypoints that each stage's own
// pass would give, and each takes its part with SelectSift. SharedSift keeps the passes of a
// run's images for the stages that come later.
// Reference: D. Lowe, Distinctive Image Features from Scale-Invariant Keypoints, IJCV 2004.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include <opencv2/core.hpp>

namespace mvf {

// What a stage asks of a SIFT pass (OpenCV's SIFT, 3 layers per octave).
struct SiftRequest {
  int max_features = 0;              // the strongest this many; 0 for all
  double contrast_threshold = 0.04;  // OpenCV's contrastThreshold, > 0
  // An image whose longer side is larger is downscaled (area averaging) to this for the pass, its
  // keypoints mapped back to its own pixels, as COLMAP's SiftExtraction.max_image_size does:
  // OpenCV's SIFT doubles the image first, so its cost grows with four times the pixels. 0 = never.
  int max_image_size = 0;

  // Whether one pass can serve both: the same image size.
  bool CanShare(const SiftRequest& other) const { return max_image_size == other.max_image_size; }
  // One pass that holds what `this` and `other` each ask for (CanShare must hold).
  SiftRequest Covering(const SiftRequest& other) const;
  // Whether a pass made for `this` holds what `other` asks for.
  bool Covers(const SiftRequest& other) const;
};

struct SiftFeatures {
  SiftRequest request;                   // the pass these came from
  std::vector<cv::KeyPoint> keypoints;   // in OpenCV's order; positions corrected (DetectSift)
  cv::Mat descriptors;                   // CV_8U, a row of 128 per keypoint: OpenCV's values, which are integers
};

// One pass over `image` (CV_8UC3 BGR or CV_8UC1), downscaled first where request.max_image_size
// asks. Keypoint positions and sizes are in the image's own pixels (centres at integers), without
// OpenCV 4.6's quarter-pixel bias.
SiftFeatures DetectSift(const cv::Mat& image, const SiftRequest& request);

// The indices into `features` (ascending, so in the pass's order) of what a pass of its own for
// `request` would give: OpenCV keeps an extremum whose contrast response is at least
// contrast_threshold / 3, and then the strongest max_features. `features.request` must cover
// `request`.
std::vector<int> SelectSift(const SiftFeatures& features, const SiftRequest& request);

// The passes of a set of images for one request, each made on first use (thread-safe: frames
// may be asked for in parallel) and kept until this is destroyed. The images must outlive it.
class SharedSift {
 public:
  SharedSift(const std::vector<cv::Mat>& images, const SiftRequest& request);
  // The passes of `frames` of `whole`, in that order (Frame(k) is whole.Frame(frames[k])): a
  // subset of the images, as a scan's keyframes (recon/scan_keyframes.h), shares its passes with
  // the whole set. `whole` must outlive it.
  SharedSift(const SharedSift& whole, std::vector<std::size_t> frames);

  const SiftFeatures& Frame(std::size_t frame) const;
  // Frame(frame) where it has been made already, else null (never makes it: for work that must
  // not hold up whoever makes the passes).
  const SiftFeatures* IfMade(std::size_t frame) const;
  const SiftRequest& request() const { return request_; }
  std::size_t size() const { return whole_ ? frames_.size() : images_->size(); }

 private:
  const std::vector<cv::Mat>* images_ = nullptr;
  const SharedSift* whole_ = nullptr;
  std::vector<std::size_t> frames_;  // into `whole_`
  SiftRequest request_;
  std::unique_ptr<std::once_flag[]> once_;
  std::unique_ptr<std::atomic<bool>[]> made_;
  mutable std::vector<SiftFeatures> features_;
};

}  // namespace mvf
