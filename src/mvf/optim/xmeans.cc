#include "mvf/optim/xmeans.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/random.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(XMeansOptions, max_clusters, max_iterations, min_variance, seed)

bool XMeansOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("max_clusters", max_clusters, 1, 64)
      .InRange("max_iterations", max_iterations, 1, 1000)
      .Greater("min_variance", min_variance, 0);
}

namespace {

// Two-means of points[indices] with k-means++ seeding; labels are 0 or 1.
std::vector<int> TwoMeans(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& indices,
                          int max_iterations, Rng& rng, Eigen::Vector3d centres[2]) {
  const int n = static_cast<int>(indices.size());
  centres[0] = points[indices[rng.UniformInt(0, n - 1)]];
  std::vector<double> d2(n);
  double total = 0;
  for (int i = 0; i < n; ++i) total += d2[i] = (points[indices[i]] - centres[0]).squaredNorm();
  double pick = rng.Uniform(0.0, total);
  int second = n - 1;
  for (int i = 0; i < n; ++i) {
    if ((pick -= d2[i]) <= 0) {
      second = i;
      break;
    }
  }
  centres[1] = points[indices[second]];
  std::vector<int> labels(n, 0);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = points[indices[i]];
      const int label = (p - centres[1]).squaredNorm() < (p - centres[0]).squaredNorm() ? 1 : 0;
      changed |= label != labels[i];
      labels[i] = label;
    }
    Eigen::Vector3d sum[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    int count[2] = {0, 0};
    for (int i = 0; i < n; ++i) {
      sum[labels[i]] += points[indices[i]];
      ++count[labels[i]];
    }
    for (int c = 0; c < 2; ++c) {
      if (count[c] > 0) centres[c] = sum[c] / count[c];
    }
    if (!changed && iteration > 0) break;
  }
  return labels;
}

// BIC (higher is better) of points[indices] modelled by the given clusters, as in Pelleg and
// Moore: identical spherical Gaussians with a pooled maximum-likelihood variance.
double Bic(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& indices,
           const std::vector<int>& labels, const Eigen::Vector3d* centres, int k, double min_variance) {
  constexpr int kDim = 3;
  const double r = static_cast<double>(indices.size());
  double squared = 0;
  std::vector<double> sizes(k, 0.0);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    squared += (points[indices[i]] - centres[labels[i]]).squaredNorm();
    sizes[labels[i]] += 1;
  }
  const double variance = std::max(min_variance, squared / (kDim * std::max(1.0, r - k)));
  double log_likelihood = -0.5 * r * kDim * std::log(2 * M_PI * variance) - 0.5 * squared / variance;
  for (double rn : sizes) {
    if (rn > 0) log_likelihood += rn * std::log(rn / r);
  }
  const double parameters = (k - 1) + kDim * k + 1;
  return log_likelihood - 0.5 * parameters * std::log(r);
}

}  // namespace

XMeansResult XMeans(const std::vector<Eigen::Vector3d>& points, const XMeansOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(!points.empty());
  Rng rng(options.seed);
  // Clusters as index lists; a cluster that did not split is final.
  std::vector<std::vector<int>> clusters(1);
  for (int i = 0; i < static_cast<int>(points.size()); ++i) clusters[0].push_back(i);
  std::vector<bool> final_cluster(1, false);
  bool split_any = true;
  while (split_any && static_cast<int>(clusters.size()) < options.max_clusters) {
    split_any = false;
    const std::size_t count = clusters.size();
    for (std::size_t c = 0; c < count && static_cast<int>(clusters.size()) < options.max_clusters; ++c) {
      if (final_cluster[c] || clusters[c].size() < 2) continue;
      const std::vector<int>& indices = clusters[c];
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int i : indices) mean += points[i];
      mean /= static_cast<double>(indices.size());
      Eigen::Vector3d children[2];
      const std::vector<int> labels = TwoMeans(points, indices, options.max_iterations, rng, children);
      const std::vector<int> parent_labels(indices.size(), 0);
      const double parent_bic = Bic(points, indices, parent_labels, &mean, 1, options.min_variance);
      const double child_bic = Bic(points, indices, labels, children, 2, options.min_variance);
      const auto ones = std::count(labels.begin(), labels.end(), 1);
      if (child_bic <= parent_bic || ones == 0 || ones == static_cast<long>(labels.size())) {
        final_cluster[c] = true;
        continue;
      }
      std::vector<int> first, second;
      for (std::size_t i = 0; i < indices.size(); ++i) (labels[i] == 0 ? first : second).push_back(indices[i]);
      clusters[c] = std::move(first);
      clusters.push_back(std::move(second));
      final_cluster.push_back(false);
      split_any = true;
    }
  }
  XMeansResult result;
  result.labels.assign(points.size(), 0);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i : clusters[c]) {
      mean += points[i];
      result.labels[i] = static_cast<int>(c);
    }
    result.centres.push_back(mean / static_cast<double>(clusters[c].size()));
  }
  return result;
}

}  // namespace mvf
