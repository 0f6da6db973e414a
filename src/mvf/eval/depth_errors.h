// Depth maps against analytic ground truth.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

struct PrimitiveDepthErrors {
  std::vector<double> errors_m;  // |depth - true z| per checked pixel; lower is better
  int misses = 0;  // pixels labelled with a primitive whose true surface the ray misses
};

struct DepthMapErrors {
  std::vector<double> errors_m;   // |estimated - true| per pixel where both have a depth
  std::size_t true_pixels = 0;    // pixels with a true depth
  double Completeness() const { return true_pixels ? static_cast<double>(errors_m.size()) / true_pixels : 0.0; }
};

// Compares two depth maps (CV_16U millimetres, 0 = none) of one view; appends to `errors`.
void CompareDepthMaps(const cv::Mat& estimated_mm, const cv::Mat& true_mm, DepthMapErrors* errors);

// For every `stride`-th pixel whose `instance` label is the id of one of `primitives`
// (instance_ids[k] for primitives[k]), compares `depth_mm` (CV_16U, millimetres) with the
// z-depth of the ray's analytic hit of that primitive.
PrimitiveDepthErrors DepthErrorsAgainstPrimitives(const cv::Mat& depth_mm, const cv::Mat& instance,
                                                  const Camera& camera, const Rigid3d& world_from_camera,
                                                  const std::vector<Primitive>& primitives,
                                                  const std::vector<int>& instance_ids, int stride = 1);

}  // namespace mvf
