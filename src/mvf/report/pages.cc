#include "mvf/report/pages.h"

#include "mvf/grasp/grasps_json.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PageOptions, viewer, report)

bool PageOptions::Check(std::string* why) const { return OptionChecks(why).Part("viewer", viewer).Part("report", report); }

void WritePages(const std::filesystem::path& out, const std::string& title, const SceneModel& model,
                const PointCloud& cloud, const std::vector<ObjectModel>& models, const CloudLabels* labels,
                const PageOptions& options, const PageEvaluation* evaluation) {
  ViewerContent content = SceneViewerContent(title, model, cloud, models, labels);
  if (!model.surface_mesh.empty()) AddSurfaceMesh(out / model.surface_mesh, &content);
  std::optional<GraspPlan> grasps;
  if (!model.grasps.empty()) {
    grasps = ReadGraspPlan(out / model.grasps);
    AddGrasps(*grasps, &content);
  }
  if (evaluation) AddTruthSolids(evaluation->true_solids, &content);
  WriteViewerPage(out / "index.html", content, options.viewer);
  WriteReportPage(out / "report.html", title, model, cloud, models, evaluation ? &evaluation->evaluation : nullptr,
                  options.report, grasps ? &*grasps : nullptr);
}

}  // namespace mvf
