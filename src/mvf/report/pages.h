// The run's two pages, written by `run` and rewritten by `eval` through one function:
// OUT/index.html (report/viewer.h) and OUT/report.html (report/report.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/primitive.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/report/report.h"
#include "mvf/report/viewer.h"
#include "mvf/util/options.h"

namespace mvf {

// The pages' options: one part of the run's options (`pages` in options.json), which `eval`
// reads back to write the pages as the run did.
struct PageOptions {
  ViewerOptions viewer;  // OUT/index.html
  ReportOptions report;  // OUT/report.html
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PageOptions);

// What an evaluation adds: its tables and curves (report.html) and the true solids as
// wireframes (index.html).
struct PageEvaluation {
  const SceneEvaluation& evaluation;
  std::vector<Primitive> true_solids;
};

// Writes `out`/index.html and `out`/report.html, each atomically: the model's layers, its dense
// `cloud` (with `labels` when given), the surface mesh and the grasps the model names (read from
// `out`), the known objects (`models` by name), and `evaluation` when given.
void WritePages(const std::filesystem::path& out, const std::string& title, const SceneModel& model,
                const PointCloud& cloud, const std::vector<ObjectModel>& models, const CloudLabels* labels,
                const PageOptions& options, const PageEvaluation* evaluation = nullptr);

}  // namespace mvf
