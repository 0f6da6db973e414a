// X-means: k-means that chooses the number of clusters itself, splitting a cluster in two while
// the Bayesian information criterion of the split beats that of the parent.
//
// Written here because the libraries at hand have k-means only (OpenCV's cv::kmeans draws from
// a global RNG, which would break the one-seed-per-algorithm rule) and the data are small (tens
// of 3-vectors, e.g. rotations in a tangent space).
// Reference: D. Pelleg, A. Moore, X-means: Extending K-means with Efficient Estimation of the
// Number of Clusters, ICML 2000.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include "mvf/util/options.h"

namespace mvf {

struct XMeansOptions {
  int max_clusters = 8;        // [1, 64]
  int max_iterations = 30;     // Lloyd iterations per k-means run, [1, 1000]
  // Floor of the per-coordinate variance in the BIC (data units squared, > 0): keeps identical
  // points from giving an infinite likelihood.
  double min_variance = 1e-8;
  std::uint64_t seed = 1;  // k-means++ seeding
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(XMeansOptions);

struct XMeansResult {
  std::vector<int> labels;                 // per point, in [0, centres.size())
  std::vector<Eigen::Vector3d> centres;    // cluster means
};

// Clusters `points` (at least one). Deterministic for a seed.
XMeansResult XMeans(const std::vector<Eigen::Vector3d>& points, const XMeansOptions& options);

}  // namespace mvf
