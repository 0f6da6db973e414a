#include "mvf/scene/run_result.h"

#include <sstream>

namespace mvf {

std::string PipelineResult::BriefReport() const {
  std::ostringstream text;
  text << num_frames << " frames, " << num_known_objects << " known objects";
  if (poses) text << "; pose refinement: " << poses->summary;
  if (dense) text << "; dense: " << dense->BriefReport();
  if (shapes) text << "; shapes: " << shapes->BriefReport();
  if (objects) text << "; objects: " << objects->BriefReport();
  if (!cached_levels.empty()) {
    text << "; unchanged since the last run, loaded: level";
    for (const int level : cached_levels) text << " " << level;
  }
  if (objects_inside_solids > 0) text << "; " << objects_inside_solids << " shape detections inside larger solids dropped";
  if (num_primitives_explained > 0) text << "; " << num_primitives_explained << " primitives explained by known objects";
  if (labels) {
    text << "; cloud points: " << labels->Count(PointLabel::kKnownObject) << " on known objects, "
         << labels->Count(PointLabel::kPrimitive) << " on primitives, " << labels->Count(PointLabel::kTable)
         << " on the table, " << labels->Count(PointLabel::kNone) << " unexplained";
  }
  if (grasps) text << "; " << grasps->BriefReport();
  return text.str();
}

}  // namespace mvf
