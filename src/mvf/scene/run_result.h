// What `mvfusion run` returns: the scene model and each level's own result.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mvf/grasp/grasp_planner.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_poses.h"
#include "mvf/recon/dense_reconstruction.h"
#include "mvf/recon/pose_refiner.h"
#include "mvf/shapes/primitive_shapes.h"

namespace mvf {

struct PipelineResult {
  SceneModel model;
  std::size_t num_frames = 0;
  std::size_t num_known_objects = 0;
  std::optional<RefinedPoses> poses;                      // Level 1's pose refiner
  std::optional<DenseResult> dense;                       // Level 1 stereo and fusion
  std::optional<PrimitiveShapesResult> shapes;            // Level 2
  std::optional<ObjectPosesResult> objects;               // Level 3
  std::vector<int> cached_levels;     // levels loaded from `out`/cache/ (stage_cache.h) instead of computed
  int num_primitives_explained = 0;  // Level 2 primitives dropped as known objects of Level 3
  // Level 3 objects of the shape detector dropped as parts of larger Level 2 solids (integration.h)
  int objects_inside_solids = 0;
  std::optional<CloudLabels> labels;  // per dense-cloud point, with Level 1 and a later level
  std::optional<GraspPlan> grasps;    // with Level 2 or 3 (computed, or loaded from `out`/cache/)
  // Seconds of every stage and bookkeeping entry this run computed, in the order they ran
  // (stage_names.h); a loaded level's timings are in the model only.
  std::vector<std::pair<std::string, double>> timings;
  std::string BriefReport() const;
};

}  // namespace mvf
