#pragma once

namespace mvf {

// Threads that parallel work may use: the process-wide TBB limit (`--threads`), else all cores.
// For libraries with their own thread pools (Ceres, COLMAP).
int AvailableThreads();

}  // namespace mvf
