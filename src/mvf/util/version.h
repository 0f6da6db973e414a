// The program's version and build id (generated at build time by cmake/build_id.cmake).
#pragma once

#include <string_view>

namespace mvf {

// CMakeLists.txt's project version, e.g. "0.1.0".
std::string_view ProgramVersion();
// 16 hex digits that change with any byte of the sources under src/: part of every cache key
// (scene/stage_cache.h), so that results cached by other code are never loaded.
std::string_view BuildId();

}  // namespace mvf
