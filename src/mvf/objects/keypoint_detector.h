// The one interface of Level 3's per-view detectors: an image and its camera in, the cuboid
// keypoints of every known-object instance found in it out. The known objects are given when a
// detector is made (see objects/detectors.h).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/sift.h"

namespace mvf {

class KeypointDetector {
 public:
  virtual ~KeypointDetector() = default;
  // Detections in frame `frame` (its index in the capture; detectors that read files use it)
  // of `image` (CV_8UC3, BGR) seen through `camera`. `sift`, when given, is the image's SIFT
  // pass that earlier stages made (geometry/sift.h): a detector on SIFT features takes its own
  // from it when it covers what the detector asks for, and makes a pass of its own otherwise.
  // Thread-safe: frames may run in parallel.
  virtual std::vector<CuboidDetection> Detect(std::size_t frame, const cv::Mat& image, const Camera& camera,
                                              const SiftFeatures* sift = nullptr) const = 0;
  virtual std::string Name() const = 0;
};

}  // namespace mvf
