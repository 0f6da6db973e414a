#include "mvf/eval/primitive_metrics.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/check.h"
#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

bool PrimitiveEvalOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("min_coverage", min_coverage, 0.0, 1.0)
      .AtLeast("max_volume_ratio", max_volume_ratio, 1)
      .AtLeast("volume_samples_per_axis", volume_samples_per_axis, 2)
      .Greater("surface_spacing_m", surface_spacing_m, 0)
      .Greater("max_threshold_m", max_threshold_m, 0);
}

namespace {

std::vector<Eigen::Vector3d> SurfacePoints(const Primitive& shape, double spacing) {
  Rng rng(1);
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3f& p : SampleSurface(shape.ToMesh(), spacing, rng).points) out.push_back(p.cast<double>());
  return out;
}

// Mean distance from each query to its nearest neighbour in `cloud`.
double MeanNearestDistance(const std::vector<Eigen::Vector3d>& queries, const std::vector<Eigen::Vector3d>& cloud) {
  if (queries.empty() || cloud.empty()) return INFINITY;
  open3d::geometry::PointCloud target;
  target.points_ = cloud;
  const open3d::geometry::KDTreeFlann tree(target);
  double sum = 0;
  std::vector<int> index;
  std::vector<double> distance_sq;
  for (const Eigen::Vector3d& q : queries) {
    tree.SearchKNN(q, 1, index, distance_sq);
    sum += std::sqrt(distance_sq[0]);
  }
  return sum / queries.size();
}

double Median(std::vector<double> values) {
  if (values.empty()) return INFINITY;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

}  // namespace

PrimitiveMetrics EvaluatePrimitives(const std::vector<Primitive>& truth, const std::vector<Primitive>& predicted,
                                    const std::vector<std::vector<Eigen::Vector3d>>& regions,
                                    const std::vector<Primitive>& ignored,
                                    const std::optional<Eigen::Vector4d>& table_plane,
                                    const PrimitiveEvalOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(regions.empty() || regions.size() == predicted.size());
  PrimitiveMetrics metrics;
  metrics.num_truth = static_cast<int>(truth.size());
  metrics.num_predictions = static_cast<int>(predicted.size());
  metrics.matches.resize(truth.size());
  // Coverage of every pair, then greedy one-to-one matching by coverage.
  std::vector<std::tuple<double, int, int>> pairs;
  for (std::size_t t = 0; t < truth.size(); ++t) {
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(truth[t], options.volume_samples_per_axis);
    for (std::size_t p = 0; p < predicted.size(); ++p) {
      const double coverage = ShareInside(samples, predicted[p]);
      if (coverage > 0) pairs.emplace_back(coverage, static_cast<int>(t), static_cast<int>(p));
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<char> used(predicted.size(), 0);
  for (const auto& [coverage, t, p] : pairs) {
    if (used[p] || metrics.matches[t].prediction >= 0) continue;
    used[p] = 1;
    metrics.matches[t].prediction = p;
    metrics.matches[t].coverage = coverage;
  }
  std::vector<double> add_s, segmentation, centre_errors, size_errors;
  int right_type = 0;
  for (std::size_t t = 0; t < truth.size(); ++t) {
    PrimitiveMatch& match = metrics.matches[t];
    if (match.prediction >= 0) {
      const Primitive& p = predicted[match.prediction];
      match.volume_ratio = p.Volume() / truth[t].Volume();
      match.detected = match.coverage >= options.min_coverage && match.volume_ratio <= options.max_volume_ratio;
      match.type_correct = p.type == truth[t].type;
      match.centre_error_m = (p.world_from_shape.translation - truth[t].world_from_shape.translation).norm();
      Eigen::Vector3d a = p.size, b = truth[t].size;
      std::sort(a.data(), a.data() + 3);
      std::sort(b.data(), b.data() + 3);
      match.size_error_m = (a - b).cwiseAbs().mean();
      const std::vector<Eigen::Vector3d> true_surface = SurfacePoints(truth[t], options.surface_spacing_m);
      match.add_s_m = MeanNearestDistance(true_surface, SurfacePoints(p, options.surface_spacing_m));
      if (!regions.empty() && !regions[match.prediction].empty()) {
        std::vector<Eigen::Vector3d> seen;
        for (const Eigen::Vector3d& s : true_surface) {
          if (!table_plane || table_plane->head<3>().dot(s) + table_plane->w() > 0.003) seen.push_back(s);
        }
        const std::vector<Eigen::Vector3d>& region = regions[match.prediction];
        match.segmentation_error_m = 0.5 * (MeanNearestDistance(region, seen) + MeanNearestDistance(seen, region));
      }
      if (match.detected) {
        ++metrics.num_detected;
        right_type += match.type_correct;
        centre_errors.push_back(match.centre_error_m);
        size_errors.push_back(match.size_error_m);
      }
    }
    add_s.push_back(match.add_s_m);
    segmentation.push_back(match.segmentation_error_m);
  }
  for (std::size_t p = 0; p < predicted.size(); ++p) {
    if (used[p]) continue;
    const std::vector<Eigen::Vector3d> samples = VolumeSamples(predicted[p], options.volume_samples_per_axis);
    const bool on_ignored = std::any_of(ignored.begin(), ignored.end(),
                                        [&](const Primitive& known) { return ShareInside(samples, known) > 0.2; });
    metrics.num_false_positives += !on_ignored;
  }
  metrics.detection_rate = truth.empty() ? 1.0 : static_cast<double>(metrics.num_detected) / truth.size();
  metrics.type_accuracy = metrics.num_detected ? static_cast<double>(right_type) / metrics.num_detected : 0.0;
  metrics.add_s = ComputeAccuracyCurve(add_s, options.max_threshold_m);
  metrics.add_s_accuracy_2cm = AccuracyAt(add_s, 0.02);
  if (!regions.empty()) metrics.segmentation = ComputeAccuracyCurve(segmentation, options.max_threshold_m);
  metrics.median_centre_error_m = Median(centre_errors);
  metrics.median_size_error_m = Median(size_errors);
  return metrics;
}

}  // namespace mvf
