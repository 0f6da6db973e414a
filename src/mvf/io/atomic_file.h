// Writes that never leave a half-written file: data goes to a temporary file beside the target,
// which is then renamed over it (atomic on POSIX file systems).
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace mvf {

// Writes `bytes` to `path` atomically; creates the parent folder. Throws std::runtime_error
// naming the path on failure, leaving any previous file untouched.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

// Pretty-printed JSON, atomically.
void WriteJsonAtomically(const std::filesystem::path& path, const nlohmann::json& json);

// For writers that need a file name (libraries that write by path): `write` receives a temporary
// path with the same extension as `path` and must create it; it is then renamed to `path`.
// `write` returns false or throws on failure; either way the temporary is removed.
void WriteViaTemporary(const std::filesystem::path& path,
                       const std::function<bool(const std::filesystem::path&)>& write);

// Reads a whole file. Throws std::runtime_error naming the path when it cannot be read.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace mvf
