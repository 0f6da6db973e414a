#include "mvf/eval/point_cloud_metrics.h"

#include <memory>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "mvf/util/check.h"

namespace mvf {

namespace {

open3d::geometry::PointCloud ToOpen3d(const PointCloud& cloud, const std::optional<Eigen::AlignedBox3d>& crop) {
  open3d::geometry::PointCloud converted;
  converted.points_.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) {
    const Eigen::Vector3d q = p.cast<double>();
    if (!crop || crop->contains(q)) converted.points_.push_back(q);
  }
  return converted;
}

// Share of `queries` with a point of `tree` within `threshold`.
double ShareWithin(const std::vector<Eigen::Vector3d>& queries, const open3d::geometry::KDTreeFlann& tree,
                   double threshold) {
  if (queries.empty()) return 0;
  const std::size_t within = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, queries.size()), std::size_t{0},
      [&](const tbb::blocked_range<std::size_t>& range, std::size_t count) {
        std::vector<int> index;
        std::vector<double> distance_squared;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          if (tree.SearchKNN(queries[i], 1, index, distance_squared) > 0 &&
              distance_squared[0] <= threshold * threshold) {
            ++count;
          }
        }
        return count;
      },
      std::plus<>());
  return static_cast<double>(within) / queries.size();
}

}  // namespace

Eigen::AlignedBox3d BoundsWithMargin(const PointCloud& cloud, double margin) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : cloud.points) box.extend(p.cast<double>());
  box.min() -= Eigen::Vector3d::Constant(margin);
  box.max() += Eigen::Vector3d::Constant(margin);
  return box;
}

std::vector<FScore> ComputeFScores(const PointCloud& reconstruction, const PointCloud& truth,
                                   const std::vector<double>& thresholds_m,
                                   const std::optional<Eigen::AlignedBox3d>& crop) {
  const open3d::geometry::PointCloud reconstructed_full = ToOpen3d(reconstruction, crop);
  const open3d::geometry::PointCloud truth_full = ToOpen3d(truth, std::nullopt);
  std::vector<FScore> scores;
  for (double threshold : thresholds_m) {
    THROW_CHECK(threshold > 0);
    FScore score;
    score.threshold_m = threshold;
    if (!reconstructed_full.points_.empty() && !truth_full.points_.empty()) {
      const std::shared_ptr<open3d::geometry::PointCloud> r = reconstructed_full.VoxelDownSample(threshold / 2);
      const std::shared_ptr<open3d::geometry::PointCloud> t = truth_full.VoxelDownSample(threshold / 2);
      const open3d::geometry::KDTreeFlann r_tree(*r), t_tree(*t);
      score.precision = ShareWithin(r->points_, t_tree, threshold);
      score.recall = ShareWithin(t->points_, r_tree, threshold);
      score.fscore = score.precision + score.recall > 0
                         ? 2 * score.precision * score.recall / (score.precision + score.recall)
                         : 0;
      score.reconstructed_points = r->points_.size();
      score.true_points = t->points_.size();
    }
    scores.push_back(score);
  }
  return scores;
}

}  // namespace mvf
