#include "mvf/eval/pose_metrics.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "mvf/util/check.h"

namespace mvf {

double AddError(const std::vector<Eigen::Vector3d>& points, const Rigid3d& truth, const Rigid3d& estimate,
                bool symmetric) {
  THROW_CHECK(!points.empty());
  std::vector<Eigen::Vector3d> true_points(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) true_points[i] = truth * points[i];
  double sum = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = estimate * p;
    if (!symmetric) {
      sum += (q - true_points[&p - points.data()]).norm();
      continue;
    }
    // Brute force: model point sets are a few hundred points.
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& t : true_points) best = std::min(best, (q - t).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(points.size());
}

std::vector<double> PoseMetrics::Errors() const {
  std::vector<double> errors;
  for (const PoseMatch& m : matches) errors.push_back(m.add_m);
  return errors;
}

namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

void Summarise(PoseMetrics* metrics) {
  const std::vector<double> errors = metrics->Errors();
  metrics->curve = ComputeAccuracyCurve(errors);
  metrics->auc = metrics->curve.auc;
  metrics->accuracy_2cm = AccuracyAt(errors, 0.02);
  std::vector<double> rotations, translations;
  for (const PoseMatch& m : metrics->matches) {
    if (m.predicted < 0) continue;
    rotations.push_back(m.rotation_deg);
    translations.push_back(m.translation_m);
  }
  metrics->median_rotation_deg = Median(rotations);
  metrics->median_translation_m = Median(translations);
}

}  // namespace

PoseMetrics EvaluatePoses(const std::vector<PoseInstance>& truth, const std::vector<PoseInstance>& predicted,
                          const std::vector<PoseEvalModel>& models) {
  auto model_of = [&](const std::string& name) -> const PoseEvalModel& {
    const auto it = std::find_if(models.begin(), models.end(), [&](const PoseEvalModel& m) { return m.name == name; });
    THROW_CHECK_MSG(it != models.end(), << "no evaluation model for '" << name << "'");
    return *it;
  };
  PoseMetrics metrics;
  metrics.num_truth = static_cast<int>(truth.size());
  metrics.num_predicted = static_cast<int>(predicted.size());
  // Every same-class pair, least ADD first.
  std::vector<std::tuple<double, int, int>> pairs;
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) {
    const PoseEvalModel& model = model_of(truth[t].name);
    for (int p = 0; p < static_cast<int>(predicted.size()); ++p) {
      if (predicted[p].name != truth[t].name) continue;
      pairs.emplace_back(AddError(model.points, truth[t].pose, predicted[p].pose, model.symmetric), t, p);
    }
  }
  for (const PoseInstance& p : predicted) model_of(p.name);
  std::sort(pairs.begin(), pairs.end());
  metrics.matches.resize(truth.size());
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) metrics.matches[t].truth = t;
  std::vector<bool> used(predicted.size(), false);
  for (const auto& [add, t, p] : pairs) {
    if (used[p] || metrics.matches[t].predicted >= 0) continue;
    used[p] = true;
    PoseMatch& match = metrics.matches[t];
    match.predicted = p;
    match.add_m = add;
    const Rigid3d& a = truth[t].pose;
    const Rigid3d& b = predicted[p].pose;
    match.rotation_deg = RotationDistanceDeg(a, b, model_of(truth[t].name).symmetric);
    match.translation_m = (a.translation - b.translation).norm();
  }
  metrics.num_false_positives = static_cast<int>(std::count(used.begin(), used.end(), false));
  Summarise(&metrics);
  return metrics;
}

PoseMetrics PoolPoseMetrics(const std::vector<PoseMetrics>& parts) {
  PoseMetrics pooled;
  for (const PoseMetrics& part : parts) {
    pooled.matches.insert(pooled.matches.end(), part.matches.begin(), part.matches.end());
    pooled.num_truth += part.num_truth;
    pooled.num_predicted += part.num_predicted;
    pooled.num_false_positives += part.num_false_positives;
  }
  Summarise(&pooled);
  return pooled;
}

}  // namespace mvf
