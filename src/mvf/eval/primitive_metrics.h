// Level 2 scores: true primitives against predicted solids.
//
// Each true primitive is matched to at most one prediction, greedily by volume coverage
// (the share of the true solid's volume inside the prediction, from a regular grid of samples).
// A true object is detected when its match covers at least min_coverage of it and has at most
// max_volume_ratio times its volume. ADD-S: the mean, over surface samples of the true solid,
// of the distance to the nearest surface sample of its match. Segmentation error: the symmetric
// mean distance between the match's region points and the true surface (without the face on the
// table, which no camera sees). Unmatched true objects have infinite errors (failures in the
// accuracy curves); unmatched predictions that do not overlap an `ignored` solid (a known object)
// are false positives.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/eval/accuracy_curve.h"
#include "mvf/geometry/primitive.h"

namespace mvf {

struct PrimitiveEvalOptions {
  double min_coverage = 0.5;
  double max_volume_ratio = 2.0;
  int volume_samples_per_axis = 16;  // grid samples inside each true solid's box
  double surface_spacing_m = 0.003;  // ADD-S surface samples
  double max_threshold_m = 0.1;      // accuracy curves over (0, max], 300 steps
  bool Check(std::string* why) const;
};

struct PrimitiveMatch {
  int prediction = -1;  // index into the predictions, -1 = none
  double coverage = 0;  // share of the true volume inside the prediction
  double volume_ratio = 0;  // predicted / true volume
  bool detected = false;
  bool type_correct = false;
  double centre_error_m = INFINITY;
  double size_error_m = INFINITY;  // mean absolute difference of the sorted extents
  double add_s_m = INFINITY;
  double segmentation_error_m = INFINITY;
};

struct PrimitiveMetrics {
  std::vector<PrimitiveMatch> matches;  // per true primitive
  int num_truth = 0, num_predictions = 0, num_detected = 0, num_false_positives = 0;
  double detection_rate = 0;  // detected / true, higher is better
  double type_accuracy = 0;   // detected with the right type / detected
  AccuracyCurve add_s;        // fitted solids
  AccuracyCurve segmentation;  // merged regions (empty curve without regions)
  double add_s_accuracy_2cm = 0;
  double median_centre_error_m = INFINITY, median_size_error_m = INFINITY;  // over detected
};

// `regions`: per prediction its region points (world frame), or empty for no segmentation
// scores. `table_plane` (n, d), when given, marks the resting faces left out of the
// segmentation score.
PrimitiveMetrics EvaluatePrimitives(const std::vector<Primitive>& truth, const std::vector<Primitive>& predicted,
                                    const std::vector<std::vector<Eigen::Vector3d>>& regions,
                                    const std::vector<Primitive>& ignored,
                                    const std::optional<Eigen::Vector4d>& table_plane,
                                    const PrimitiveEvalOptions& options = {});

}  // namespace mvf
