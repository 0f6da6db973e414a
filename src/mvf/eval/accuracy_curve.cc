#include "mvf/eval/accuracy_curve.h"

#include "mvf/util/check.h"

namespace mvf {

double AccuracyAt(const std::vector<double>& errors, double threshold) {
  if (errors.empty()) return 0;
  std::size_t below = 0;
  for (double e : errors) below += e < threshold;
  return static_cast<double>(below) / errors.size();
}

AccuracyCurve ComputeAccuracyCurve(const std::vector<double>& errors, double max_threshold, int steps) {
  THROW_CHECK(max_threshold > 0 && steps >= 1);
  AccuracyCurve curve;
  double sum = 0;
  for (int k = 1; k <= steps; ++k) {
    const double tau = max_threshold * k / steps;
    curve.thresholds.push_back(tau);
    curve.accuracy.push_back(AccuracyAt(errors, tau));
    sum += curve.accuracy.back();
  }
  curve.auc = sum / steps;
  return curve;
}

}  // namespace mvf
