// Local features of every frame (SIFT, OpenCV), the input of pose refinement.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mvf {

struct FeatureOptions {
  int max_features = 3000;          // per image, strongest first, [100, 20000]
  // SIFT contrast threshold (OpenCV default 0.04). Low, so that weakly textured images (plaster,
  // plain boxes) still give features; textured ones hit max_features first. (0, 0.2]
  double contrast_threshold = 0.008;
  bool Check(std::string* why) const;
};

struct FrameFeatures {
  std::vector<Eigen::Vector2d> keypoints;  // pixels, as detected (distorted), pixel-centre convention
  cv::Mat descriptors;                     // CV_32F, one row of 128 per keypoint, L2-normalised
  std::vector<Eigen::Vector3f> colors;     // RGB in [0, 1] at each keypoint
};

// SIFT on one BGR image.
FrameFeatures ExtractFeatures(const cv::Mat& image, const FeatureOptions& options);

}  // namespace mvf
