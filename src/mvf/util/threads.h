#pragma once

namespace mvf {

// Threads that parallel work may use: the process-wide TBB limit (`--threads`), else all cores.
// For libraries with their own thread pools (Ceres, COLMAP).
int AvailableThreads();

// Gives the calling thread the lowest scheduling priority (Linux: nice 19 for this thread only;
// elsewhere nothing), so that work started ahead of need runs on cores the rest leaves idle.
void LowerThisThreadsPriority();

}  // namespace mvf
