#include "mvf/eval/point_cloud_metrics.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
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

PointCloud SurfaceSeenByViews(const PointCloud& surface, const std::vector<Camera>& cameras,
                              const std::vector<Rigid3d>& world_from_camera, const std::vector<cv::Mat>& true_depth_m,
                              int min_views, double tolerance_m) {
  THROW_CHECK(cameras.size() == world_from_camera.size() && cameras.size() == true_depth_m.size());
  std::vector<Rigid3d> camera_from_world;
  for (const Rigid3d& pose : world_from_camera) camera_from_world.push_back(pose.Inverse());
  std::vector<char> seen(surface.size(), 0);
  const tbb::blocked_range<std::size_t> all(0, surface.size());
  tbb::parallel_for(all, [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      int views = 0;
      for (std::size_t v = 0; v < cameras.size() && views < min_views; ++v) {
        const Eigen::Vector3d p = camera_from_world[v] * surface.points[i].cast<double>();
        if (p.z() <= 0) continue;
        const Eigen::Vector2d pixel = cameras[v].Project(p);
        if (!cameras[v].InImage(pixel)) continue;
        const cv::Mat& depth = true_depth_m[v];
        const int x0 = static_cast<int>(std::floor(pixel.x())), y0 = static_cast<int>(std::floor(pixel.y()));
        const double tolerance = tolerance_m + 0.01 * p.z();
        bool visible = false;
        for (int y = std::max(y0, 0); y <= std::min(y0 + 1, depth.rows - 1) && !visible; ++y) {
          for (int x = std::max(x0, 0); x <= std::min(x0 + 1, depth.cols - 1) && !visible; ++x) {
            const float d = depth.at<float>(y, x);
            visible = d > 0 && std::abs(d - p.z()) <= tolerance;
          }
        }
        views += visible;
      }
      seen[i] = views >= min_views;
    }
  });
  PointCloud result;
  for (std::size_t i = 0; i < surface.size(); ++i) {
    if (seen[i]) result.points.push_back(surface.points[i]);
  }
  return result;
}

}  // namespace mvf
