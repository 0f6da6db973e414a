// Change detectors for cache keys (scene/stage_cache.h) and backends' stamps of the files they
// read (util/registry.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mvf {

// 64-bit FNV-1a of the parts (each length-prefixed), as 16 hex digits: a change detector, not a
// cryptographic hash (a few lines, so no library).
std::string HashKey(const std::vector<std::string>& parts);

// A file's path, size and modification time ("PATH:missing" when it is not there).
std::string FileStamp(const std::filesystem::path& file);

}  // namespace mvf
