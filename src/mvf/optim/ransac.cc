#include "mvf/optim/ransac.h"

namespace mvf {

bool RansacOptions::Check(std::string* why) const {
  auto fail = [why](const char* text) {
    if (why) *why = text;
    return false;
  };
  if (!(inlier_threshold > 0)) return fail("inlier_threshold must be > 0");
  if (min_iterations < 1) return fail("min_iterations must be >= 1");
  if (max_iterations < min_iterations) return fail("max_iterations must be >= min_iterations");
  if (!(confidence > 0 && confidence < 1)) return fail("confidence must be in (0, 1)");
  return true;
}

}  // namespace mvf
