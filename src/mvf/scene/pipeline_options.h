// The options of `mvfusion run`: one part per level and per output, each bound to JSON beside its
// own struct (util/options.h); this file composes them. `run --config FILE` reads this JSON, and
// every run writes it to OUT/options.json.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/export/planner_exports.h"
#include "mvf/grasp/grasp_planner.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/integration/integration.h"
#include "mvf/objects/object_poses.h"
#include "mvf/recon/dense_reconstruction.h"
#include "mvf/recon/pose_refiner.h"
#include "mvf/recon/scan_keyframes.h"
#include "mvf/report/pages.h"
#include "mvf/shapes/primitive_shapes.h"
#include "mvf/util/options.h"

namespace mvf {

struct PipelineOptions {
  std::vector<int> levels = {1, 2, 3};  // levels requested, each in {1, 2, 3}, no repeats
  PoseRefinerRegistry::Choice pose_refiner{PoseRefiners(), "mvfusion"};  // Level 1's poses (recon/pose_refiner.h)
  ScanKeyframeOptions scan_keyframes;  // Level 1 refines a scan's keyframes, follows the rest
  DenseOptions dense;  // Level 1 stereo and fusion
  PrimitiveShapesOptions shapes;  // Level 2
  ObjectPosesOptions objects;     // Level 3
  IntegrationOptions integration;  // known objects win over primitives
  CloudLabelOptions labels;        // OUT/labelled_cloud.ply
  OctoMapOptions octomap;         // OUT/occupancy.bt
  GraspOptions grasps;            // OUT/grasps.json: for every object of the integrated scene
  PageOptions pages;              // OUT/index.html, OUT/report.html
  // Also write intermediate files to `out`/debug/: Level 2's raw and refined virtual depth maps
  // (16-bit PNG, millimetres) and its per-view instance labels (8-bit PNG, 0 = none); Level 3's
  // per-frame detections (detection files, loadable with the "files" detector).
  bool debug = false;
  bool Check(std::string* why) const;
  bool Requests(int level) const { return std::find(levels.begin(), levels.end(), level) != levels.end(); }
};
MVF_DECLARE_OPTIONS_JSON(PipelineOptions);

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options);
// Fields absent keep their defaults; unknown keys throw std::runtime_error naming them.
PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context);

}  // namespace mvf
