// Local features of every frame (SIFT, OpenCV), the input of pose refinement.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mvf/geometry/sift.h"
#include "mvf/util/options.h"

namespace mvf {

struct FeatureOptions {
  int max_features = 3000;          // per image, strongest first, [100, 20000]
  // SIFT contrast threshold (OpenCV default 0.04). Low, so that weakly textured images (plaster,
  // plain boxes) still give features; textured ones hit max_features first. (0, 0.2]
  double contrast_threshold = 0.008;
  // Images whose longer side is larger are downscaled to this for SIFT (SiftRequest): 1280x720
  // to 960x540, its features 1.6x faster, its poses as accurate (3 seeds of the pose benchmark's
  // 1280x720 capture; docs/decisions/2026-12-24-sift-on-960-pixels.md); 640x480 keeps its
  // size. Level 3's textured detector asks the same (objects/textured_model_detector.h), so
  // that one pass serves both. 0 = never, else [320, 16384].
  int max_image_size = 960;
  bool Check(std::string* why) const;
  SiftRequest Sift() const { return {max_features, contrast_threshold, max_image_size}; }
};
MVF_DECLARE_OPTIONS_JSON(FeatureOptions);

struct FrameFeatures {
  std::vector<Eigen::Vector2d> keypoints;  // pixels, as detected (distorted), pixel-centre convention
  // SIFT's descriptors as OpenCV makes them (integers 0-255), one row of 128 per keypoint, in
  // CV_16S so that the matcher's dot products are exact integer ones (recon/matching.cc), and
  // the inverse of each row's length.
  cv::Mat descriptors;
  std::vector<float> inverse_norms;
  std::vector<Eigen::Vector3f> colors;     // RGB in [0, 1] at each keypoint
};

// The exact dot product of two descriptor rows of FrameFeatures (128 integers of CV_16S each);
// inline, so that the compiler makes it pmaddwd in the matcher's loop (8 products an instruction).
inline std::int32_t DescriptorDot(const std::int16_t* a, const std::int16_t* b) {
  std::int32_t dot = 0;
  for (int d = 0; d < 128; ++d) dot += std::int32_t{a[d]} * b[d];
  return dot;
}

// The features of one BGR image from its SIFT pass (`sift`, which must cover options.Sift()).
FrameFeatures ExtractFeatures(const cv::Mat& image, const SiftFeatures& sift, const FeatureOptions& options);

// The same with a pass of its own.
FrameFeatures ExtractFeatures(const cv::Mat& image, const FeatureOptions& options);

}  // namespace mvf
