// The paper's integrated detection rate (its Table I): the share of all objects on the table,
// unknown and known, that the system reports, by the Level 2 rule: a reported solid (a primitive,
// or a known object's cuboid at its fused pose) covers at least half of the true solid's volume
// and is at most twice as large (PrimitiveEvalOptions), one report per object. Scored for the
// primitives alone (Level 2 before the known objects explain some of them), the known objects
// alone (which cannot find an unknown object) and the integrated scene.
#pragma once

#include <vector>

#include "mvf/eval/primitive_metrics.h"
#include "mvf/geometry/primitive.h"

namespace mvf {

struct DetectionRates {
  int num_objects = 0;  // unknown + known
  int num_unknown = 0, num_known = 0;
  int primitives_detected = 0, known_detected = 0, integrated_detected = 0;
  double primitives_rate = 0, known_rate = 0, integrated_rate = 0;  // detected / objects, higher is better
};

// `true_unknown`: the true primitives; `true_known`: the known objects' true cuboids;
// `all_primitives`: Level 2's solids (kept and explained); `kept_primitives`: those the scene
// reports; `known_solids`: the found known objects' cuboids at their poses.
DetectionRates EvaluateDetectionRates(const std::vector<Primitive>& true_unknown, const std::vector<Primitive>& true_known,
                                      const std::vector<Primitive>& all_primitives,
                                      const std::vector<Primitive>& kept_primitives,
                                      const std::vector<Primitive>& known_solids,
                                      const PrimitiveEvalOptions& options = {});

}  // namespace mvf
