#include "mvf/util/threads.h"

#include <algorithm>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

namespace mvf {

int AvailableThreads() {
  // global_control caps TBB's workers but not what this_task_arena reports, so take the minimum.
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return std::max(1, std::min(static_cast<int>(limit), tbb::this_task_arena::max_concurrency()));
}

void LowerThisThreadsPriority() {
#if defined(__linux__)
  // Linux applies a nice value to the one thread whose id is given (not POSIX's whole process).
  // Lowering it needs no privilege; a failure leaves the thread as it was, which is only slower.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
#endif
}

}  // namespace mvf
