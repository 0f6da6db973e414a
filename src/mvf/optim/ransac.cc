#include "mvf/optim/ransac.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(RansacOptions, inlier_threshold, min_iterations, max_iterations, confidence, seed)

bool RansacOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("inlier_threshold", inlier_threshold, 0)
      .AtLeast("min_iterations", min_iterations, 1)
      .AtLeast("max_iterations", max_iterations, min_iterations)
      .InOpen("confidence", confidence, 0.0, 1.0);
}

}  // namespace mvf
