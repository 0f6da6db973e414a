// A keypoint detector that needs no training: it renders each known object's textured model from
// viewpoints all around it, keeps the SIFT features of those templates with the 3D model points
// under them, matches each image's SIFT features against all of them at once, and finds every
// instance of an object by PnP-RANSAC on its matches (repeated on the matches left over, so
// several instances of one object are found). The cuboid keypoints are projected from each
// estimated pose, with a confidence that grows with its inlier support.
// Reference: D. Lowe, Distinctive Image Features from Scale-Invariant Keypoints, IJCV 2004.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mvf/objects/keypoint_detector.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct TexturedModelDetectorOptions {
  int template_views = 48;       // viewpoints per object, spread evenly over a sphere, [4, 1000]
  int template_size_px = 320;    // square template image side, [64, 2048]
  double template_fill = 0.7;    // share of the template the object's bounding sphere spans, (0, 1]
  int max_template_features = 500;  // per template, strongest first, [10, 10000]
  int max_image_features = 4000;    // per image, [100, 50000]
  double sift_contrast_threshold = 0.01;  // OpenCV SIFT, (0, 0.2]
  // Images whose longer side is larger are downscaled to this for SIFT, as Level 1's
  // (recon/features.h), so that one pass serves both. 0 = never, else [320, 16384].
  int sift_max_image_size = 960;
  // Lowe's ratio test against the best match that lies elsewhere on the model (more than
  // `distinct_point_m` away, or on another object): views of one point in two templates are not
  // rivals. [0.5, 1]
  double ratio = 0.85;
  double distinct_point_m = 0.01;
  int flann_checks = 32;  // leaves visited per query in the randomised kd-trees, [1, 4096]
  double ransac_reprojection_px = 6;  // PnP-RANSAC inlier threshold, > 0
  int ransac_iterations = 1000;       // [10, 100000]
  int min_inliers = 10;               // an instance needs this many inliers, [6, 10000]
  // Confidence of each keypoint: 1 - exp(-inliers / confidence_inliers), (0, 1000].
  double confidence_inliers = 25;
  int max_instances = 3;  // per object per image, [1, 20]
  std::uint64_t seed = 1;  // kd-tree randomisation
  bool Check(std::string* why) const;
  // What the detector asks of an image's SIFT pass.
  SiftRequest ImageSift() const { return {max_image_features, sift_contrast_threshold, sift_max_image_size}; }
};
MVF_DECLARE_OPTIONS_JSON(TexturedModelDetectorOptions);

class TexturedModelDetector final : public KeypointDetector {
 public:
  // Renders the templates of `models` (in parallel). Throws std::invalid_argument for invalid options.
  TexturedModelDetector(const std::vector<ObjectModel>& models, const TexturedModelDetectorOptions& options);
  ~TexturedModelDetector() override;

  std::vector<CuboidDetection> Detect(std::size_t frame, const cv::Mat& image, const Camera& camera,
                                      const SiftFeatures* sift = nullptr) const override;
  std::string Name() const override { return "textured"; }

  int NumTemplateFeatures() const;
  double TemplateSeconds() const { return template_s_; }

 private:
  struct Database;
  std::vector<ObjectModel> models_;
  TexturedModelDetectorOptions options_;
  std::unique_ptr<Database> database_;
  double template_s_ = 0;
};

}  // namespace mvf
