#include "mvf/util/threads.h"

#include <algorithm>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

namespace mvf {

int AvailableThreads() {
  // global_control caps TBB's workers but not what this_task_arena reports, so take the minimum.
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::max(1, std::min(static_cast<int>(limit), tbb::this_task_arena::max_concurrency()));
}

}  // namespace mvf
