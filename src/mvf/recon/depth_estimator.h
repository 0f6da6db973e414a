// Level 1's depth estimators, a registry (util/registry.h): each reference view's depth map from
// its source views within its sparse depth range. Built in: "plane_sweep" (plane_sweep.h, the
// default); a PatchMatch or learned estimator joins as a file pair and one line in
// depth_estimator.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mvf/recon/plane_sweep.h"
#include "mvf/util/registry.h"

namespace mvf {

class DepthEstimator {
 public:
  virtual ~DepthEstimator() = default;
  virtual std::string Name() const = 0;
  // The pyramid levels every StereoView given to Estimate must have (MakeStereoView).
  virtual int NumLevels() const = 0;
  // Depth of `reference` from `sources` (at least one) within the sparse depth range
  // [min_depth, max_depth]; `table_plane` (world frame, n.x + d = 0) when Level 1 found one in the
  // sparse points, a prior the estimator may use. Thread-safe: callers run reference views in
  // parallel.
  virtual DepthMap Estimate(const StereoView& reference, const std::vector<const StereoView*>& sources,
                            double min_depth, double max_depth,
                            const std::optional<Eigen::Vector4d>& table_plane) const = 0;
  // The second pass after every reference view has its first (Estimate): `first_depth` again,
  // made consistent with the neighbours' first-pass depth maps (for the plane sweep,
  // RefineDepthMapGeometric). Thread-safe.
  virtual DepthMap RefineGeometric(const StereoView& reference, const std::vector<const StereoView*>& sources,
                                   const cv::Mat& first_depth, const std::vector<DepthNeighbour>& neighbours,
                                   double min_depth, double max_depth,
                                   const std::optional<Eigen::Vector4d>& table_plane) const = 0;
};

using DepthEstimatorRegistry = BackendRegistry<DepthEstimator>;

// The registry, with the built-in estimators added on first use.
DepthEstimatorRegistry& DepthEstimators();

}  // namespace mvf
