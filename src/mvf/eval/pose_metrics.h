// Known-object pose accuracy (docs/references.md): ADD, the mean distance between the model's points
// under the true and the estimated pose, and ADD-S for symmetric objects, the mean distance from
// each estimated point to the closest true one. Predictions are matched to the true instances of
// their class one to one, least ADD first; an unmatched true instance counts as a failure.
// Reference: Hinterstoisser et al., Model Based Training, Detection and Pose Estimation of
// Texture-Less 3D Objects in Heavily Cluttered Scenes, ACCV 2012 (ADD); Xiang et al., PoseCNN,
// RSS 2018 (ADD-S, accuracy-threshold curves).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/eval/accuracy_curve.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

// A class as evaluation sees it: points on its surface (object frame, metres) and its symmetry.
struct PoseEvalModel {
  std::string name;
  std::vector<Eigen::Vector3d> points;
  bool symmetric = false;  // score by ADD-S
};

struct PoseInstance {
  std::string name;
  Rigid3d pose;  // world_from_object, or camera_from_object for single-view scoring
};

// ADD (or ADD-S when `symmetric`) of `estimate` against `truth` over `points`, metres.
double AddError(const std::vector<Eigen::Vector3d>& points, const Rigid3d& truth, const Rigid3d& estimate,
                bool symmetric);

struct PoseMatch {
  int truth = 0;       // index in the true instances
  int predicted = -1;  // index in the predictions; -1 = missed
  double add_m = std::numeric_limits<double>::infinity();  // ADD or ADD-S
  // Angle of the relative rotation (for a symmetric class, between the symmetry axes: z), and
  // the distance of the origins; infinite when missed.
  double rotation_deg = std::numeric_limits<double>::infinity();
  double translation_m = std::numeric_limits<double>::infinity();
};

struct PoseMetrics {
  std::vector<PoseMatch> matches;  // one per true instance
  int num_truth = 0;
  int num_predicted = 0;
  int num_false_positives = 0;  // predictions matched to no true instance
  AccuracyCurve curve;          // ADD(-S) over 0-10 cm, 300 steps
  double auc = 0;               // higher is better, [0, 1]
  double accuracy_2cm = 0;      // share of true instances with ADD(-S) < 2 cm
  double median_rotation_deg = 0;     // over matched instances (0 when none)
  double median_translation_m = 0;
  // The error list, for pooling several scenes or views into one curve.
  std::vector<double> Errors() const;
};

// Matches `predicted` to `truth` class by class. Every name must have a model in `models`
// (std::invalid_argument otherwise).
PoseMetrics EvaluatePoses(const std::vector<PoseInstance>& truth, const std::vector<PoseInstance>& predicted,
                          const std::vector<PoseEvalModel>& models);

// Metrics of pooled matches (e.g. all views of a scene or all scenes): curve, AUC, accuracy at
// 2 cm, medians; num_* summed.
PoseMetrics PoolPoseMetrics(const std::vector<PoseMetrics>& parts);

}  // namespace mvf
