// RANSAC as a template over an estimator (PoseLib style), with MSAC scoring and adaptive stopping.
//
// An estimator provides:
//   using Model = ...;
//   static constexpr int kSampleSize;                        // minimal sample
//   std::size_t NumData() const;
//   bool Estimate(const std::size_t* sample, Model* model) const;  // false for a degenerate sample
//   double Residual(const Model& model, std::size_t i) const;      // >= 0, same unit as the threshold
//
// Reference: Torr and Zisserman, MLESAC: A New Robust Estimator with Application to Estimating
// Image Geometry, CVIU 2000 (the truncated-quadratic MSAC score).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

struct RansacOptions {
  double inlier_threshold = 0.005;  // residual below which a datum is an inlier, > 0 (estimator's unit)
  int min_iterations = 20;          // >= 1
  int max_iterations = 1000;        // >= min_iterations
  double confidence = 0.999;        // of having drawn one all-inlier sample, in (0, 1)
  std::uint64_t seed = 1;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(RansacOptions);

template <typename Model>
struct RansacResult {
  std::optional<Model> model;   // nullopt when every sample was degenerate or too few data
  std::vector<char> inliers;    // per datum, for `model`
  std::size_t num_inliers = 0;
  int iterations = 0;
  double InlierRatio() const { return inliers.empty() ? 0.0 : double(num_inliers) / double(inliers.size()); }
};

template <typename Estimator>
RansacResult<typename Estimator::Model> Ransac(const Estimator& estimator, const RansacOptions& options) {
  using Model = typename Estimator::Model;
  constexpr int k = Estimator::kSampleSize;
  RansacResult<Model> result;
  const std::size_t n = estimator.NumData();
  if (n < static_cast<std::size_t>(k)) return result;
  Rng rng(options.seed);
  const double threshold_sq = options.inlier_threshold * options.inlier_threshold;
  double best_cost = INFINITY;
  std::size_t best_inliers = 0;
  int needed = options.max_iterations;
  std::size_t sample[k];
  Model model;
  for (int iteration = 0; iteration < std::max(needed, options.min_iterations) &&
                          iteration < options.max_iterations;
       ++iteration) {
    result.iterations = iteration + 1;
    for (int s = 0; s < k; ++s) {
      bool repeated = true;
      while (repeated) {
        sample[s] = static_cast<std::size_t>(rng.UniformInt(0, static_cast<int>(n - 1)));
        repeated = std::find(sample, sample + s, sample[s]) != sample + s;
      }
    }
    if (!estimator.Estimate(sample, &model)) continue;
    double cost = 0;
    std::size_t inliers = 0;
    for (std::size_t i = 0; i < n && cost < best_cost; ++i) {
      const double r = estimator.Residual(model, i);
      const double r_sq = r * r;
      cost += std::min(r_sq, threshold_sq);
      inliers += r_sq < threshold_sq;
    }
    if (cost >= best_cost) continue;
    best_cost = cost;
    best_inliers = inliers;
    result.model = model;
    const double ratio = static_cast<double>(best_inliers) / static_cast<double>(n);
    const double all_inlier = std::pow(ratio, k);
    if (all_inlier >= 1.0) {
      needed = 0;
    } else if (all_inlier > 0) {
      needed = static_cast<int>(std::ceil(std::log(1.0 - options.confidence) / std::log(1.0 - all_inlier)));
    }
  }
  if (!result.model) return result;
  result.inliers.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    result.inliers[i] = estimator.Residual(*result.model, i) < options.inlier_threshold;
    result.num_inliers += result.inliers[i];
  }
  return result;
}

}  // namespace mvf
