// Realistic per-view cuboid-keypoint detections made from the truth, for robustness sweeps of
// Level 3 without a trained network: pixel noise, missing keypoints, swapped keypoints, outlier
// detections (a wrong pose near the object) and views in which a visible object is missed.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/util/random.h"

namespace mvf {

struct DetectionNoiseOptions {
  double pixel_sigma = 3;          // Gaussian noise per keypoint coordinate, pixels, [0, 100]
  double missing_rate = 0.2;       // share of keypoints reported missing, [0, 1)
  double swap_rate = 0.05;         // probability that a detection has two keypoints swapped, [0, 1]
  // Probability that a detection is an outlier: the keypoints of a random rotation at a position
  // `outlier_offset_m` (per axis, Gaussian) from the truth, [0, 1].
  double outlier_rate = 0.1;
  double outlier_offset_m = 0.05;  // >= 0
  double missed_view_rate = 0.1;   // probability that a visible object is not detected, [0, 1]
  int min_visible_pixels = 400;    // less visible objects are never detected, >= 0
  // Confidence of a present keypoint, uniform in [min_confidence, 1]; outliers draw from the same
  // range, as a network's false positives are often confident.
  double min_confidence = 0.4;     // (0, 1]
  bool Check(std::string* why) const;
};

// One object in one view, as the simulator needs it.
struct TrueObjectInView {
  std::string name;
  Rigid3d camera_from_object;
  std::array<Eigen::Vector3d, kNumCuboidKeypoints> keypoints_in_object;
  int visible_pixels = 0;
};

// Detections of the objects in one view. Keypoints that project outside the image or behind the
// camera are missing. Detections with fewer than 4 keypoints left are dropped.
std::vector<CuboidDetection> SimulateDetections(const Camera& camera, const std::vector<TrueObjectInView>& objects,
                                                const DetectionNoiseOptions& options, Rng& rng);

}  // namespace mvf
