#include "mvf/eval/detection_rate.h"

namespace mvf {

DetectionRates EvaluateDetectionRates(const std::vector<Primitive>& true_unknown, const std::vector<Primitive>& true_known,
                                      const std::vector<Primitive>& all_primitives,
                                      const std::vector<Primitive>& kept_primitives,
                                      const std::vector<Primitive>& known_solids, const PrimitiveEvalOptions& options) {
  std::vector<Primitive> truth = true_unknown;
  truth.insert(truth.end(), true_known.begin(), true_known.end());
  const auto detected = [&](const std::vector<Primitive>& reported) {
    return EvaluatePrimitives(truth, reported, {}, {}, std::nullopt, options).num_detected;
  };
  std::vector<Primitive> integrated = kept_primitives;
  integrated.insert(integrated.end(), known_solids.begin(), known_solids.end());
  DetectionRates rates;
  rates.num_unknown = static_cast<int>(true_unknown.size());
  rates.num_known = static_cast<int>(true_known.size());
  rates.num_objects = rates.num_unknown + rates.num_known;
  rates.primitives_detected = detected(all_primitives);
  rates.known_detected = detected(known_solids);
  rates.integrated_detected = detected(integrated);
  const double n = std::max(1, rates.num_objects);
  rates.primitives_rate = rates.primitives_detected / n;
  rates.known_rate = rates.known_detected / n;
  rates.integrated_rate = rates.integrated_detected / n;
  return rates;
}

}  // namespace mvf
