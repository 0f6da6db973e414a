// Accuracy-threshold curves and their area (docs/references.md): accuracy(tau) = share of the true
// instances whose error is below tau, a missed instance (infinite error) counting as a failure;
// tau in (0, max_threshold] in `steps` steps; AUC = area / max_threshold, in [0, 1], higher is better.
#pragma once

#include <vector>

namespace mvf {

struct AccuracyCurve {
  std::vector<double> thresholds;  // metres
  std::vector<double> accuracy;    // per threshold, [0, 1]
  double auc = 0;
};

// `errors` one per true instance (metres; +infinity for a missed one).
AccuracyCurve ComputeAccuracyCurve(const std::vector<double>& errors, double max_threshold = 0.1, int steps = 300);

// Share of `errors` below `threshold` (0 for none).
double AccuracyAt(const std::vector<double>& errors, double threshold);

}  // namespace mvf
