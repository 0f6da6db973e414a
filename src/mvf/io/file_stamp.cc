#include "mvf/io/file_stamp.h"

#include <cstdint>
#include <cstdio>
#include <string_view>

namespace mvf {

namespace {

void Mix(std::uint64_t* hash, std::string_view bytes) {
  for (const char c : bytes) {
    *hash ^= static_cast<unsigned char>(c);
    *hash *= 0x100000001b3ULL;
  }
}

}  // namespace

std::string FileStamp(const std::filesystem::path& file) {
  std::error_code error;
  const auto size = std::filesystem::file_size(file, error);
  if (error) return file.string() + ":missing";
  const auto time = std::filesystem::last_write_time(file, error);
  return file.string() + ":" + std::to_string(size) + ":" + std::to_string(time.time_since_epoch().count());
}

std::string HashKey(const std::vector<std::string>& parts) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const std::string& part : parts) {
    Mix(&hash, std::to_string(part.size()) + ":");
    Mix(&hash, part);
  }
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace mvf
