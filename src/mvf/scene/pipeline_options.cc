#include "mvf/scene/pipeline_options.h"

#include <algorithm>
#include <stdexcept>

#include "mvf/io/json_fields.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PipelineOptions, levels, pose_refiner, scan_keyframes, dense, shapes, objects, integration, labels, octomap, grasps, pages, debug)

bool PipelineOptions::Check(std::string* why) const {
  std::vector<int> sorted = levels;
  std::sort(sorted.begin(), sorted.end());
  return OptionChecks(why)
      .That(std::all_of(levels.begin(), levels.end(), [](int l) { return l >= 1 && l <= 3; }) &&
                std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end(),
            "levels", levels, "must be distinct values among 1, 2, 3")
      .Part("pose_refiner", pose_refiner)
      .Part("scan_keyframes", scan_keyframes)
      .Part("dense", dense)
      .Part("shapes", shapes)
      .Part("objects", objects)
      .Part("integration", integration)
      .Part("labels", labels)
      .Part("octomap", octomap)
      .Part("grasps", grasps)
      .Part("pages", pages);
}

nlohmann::json PipelineOptionsToJson(const PipelineOptions& options) { return options; }

PipelineOptions PipelineOptionsFromJson(const nlohmann::json& json, const std::string& context) {
  return OptionsFromJson<PipelineOptions>(json, PipelineOptionsToJson(PipelineOptions()), context);
}

}  // namespace mvf
