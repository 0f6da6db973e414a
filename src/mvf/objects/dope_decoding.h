// DOPE's decoding of belief and affinity maps into cuboid-keypoint detections (docs/references.md):
// smoothed belief peaks, sub-pixel refinement by the raw-map weighted mean over a window,
// centroid peaks start objects, corner peaks join the nearest object whose affinity direction
// agrees; partial detections are kept for multi-view fusion.
// Reference: Tremblay et al., Deep Object Pose Estimation for Semantic Robotic Grasping of
// Household Objects, CoRL 2018.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/util/options.h"

namespace mvf {

struct DopeDecodingOptions {
  double smoothing_sigma = 3;       // Gaussian sigma on the belief maps, map pixels, >= 0
  double peak_threshold = 0.01;     // a peak's smoothed belief must exceed this, [0, 1]
  double object_threshold = 0.1;    // a centroid peak above this starts an object, [0, 1]
  double corner_threshold = 0.1;    // a corner peak above this may join an object, [0, 1]
  // Sub-pixel refinement of a peak. kWindowMean is DOPE's: the raw belief's weighted mean over a
  // window (pulled towards the peak pixel when the window truncates the peak: up to 0.4 map
  // pixels, 3 image pixels, for a 5 x 5 window on a peak of sigma 2). kGaussian (default) fits a
  // parabola to the log of the smoothed belief through the peak and its 4 neighbours, exact for
  // Gaussian peaks whatever the window.
  enum class Refinement { kWindowMean, kGaussian };
  Refinement refinement = Refinement::kGaussian;
  // kWindowMean's window side, map pixels, odd: 5 for the original YCB weights, 11 for HOPE's.
  int window = 5;
  // A corner joins an object when its affinity's unit vector and the unit vector towards the
  // centroid differ by less than this (norm of the difference), [0, 2].
  double max_affinity_difference = 0.5;
  int min_keypoints = 4;     // partial detections with fewer keypoints are dropped, [1, 9]
  int output_stride = 8;     // input pixels per map pixel
  // Added to map coordinates before scaling by the stride (DOPE's upsampling offset).
  double upsampling_offset = 0.4395;
  bool Check(std::string* why) const;
};
MVF_DEFINE_ENUM_NAMES(DopeDecodingOptions::Refinement, {DopeDecodingOptions::Refinement::kGaussian, "gaussian"},
                      {DopeDecodingOptions::Refinement::kWindowMean, "window_mean"});
MVF_DECLARE_OPTIONS_JSON(DopeDecodingOptions);

// `belief`: 9 maps (8 corners, centroid), `affinity`: 16 maps (x, y per corner), all CV_32F of one
// size. Keypoints come out in input-image pixels (pixel-centre convention) with the raw belief
// at the peak as confidence (clamped to (0, 1]); `object` is left empty for the caller.
std::vector<CuboidDetection> DecodeDope(const std::vector<cv::Mat>& belief, const std::vector<cv::Mat>& affinity,
                                        const DopeDecodingOptions& options);

}  // namespace mvf
