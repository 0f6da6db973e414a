// OUT/report.html: one page with what a run did and, after `eval`, how well: per-stage timings and
// counts; one picture per level rendered from an overview camera (the cloud; the primitives over
// it; the known objects over it); and with an evaluation (report/evaluation.h) the camera pose
// table, the cloud F-scores, the Level 2 and Level 3 accuracy-threshold curves as SVG plots, the
// pose error table and the detection-rate table. Self-contained (pictures inline), no scripts.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "mvf/geometry/point_cloud.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct ReportOptions {
  int picture_width_px = 480;  // pictures are 4:3, [64, 4096]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ReportOptions);

struct SceneEvaluation;  // report/evaluation.h
struct GraspPlan;        // grasp/grasp_planner.h

// Writes the page atomically. `evaluation` may be null (a run without ground truth), and so may
// `grasps` (a run without Level 2 or 3).
void WriteReportPage(const std::filesystem::path& path, const std::string& title, const SceneModel& model,
                     const PointCloud& cloud, const std::vector<ObjectModel>& models,
                     const SceneEvaluation* evaluation, const ReportOptions& options = {},
                     const GraspPlan* grasps = nullptr);

}  // namespace mvf
