// The shared part of the libFuzzer targets: each reader reads files, so an input is written to a
// file (one per process, under the temp folder) and the reader is called on it. Bad data must end
// in std::runtime_error (the tier for bad external data, docs/architecture.md); any other exception, a crash
// or a sanitizer report is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace mvf::fuzz {

// A folder of this process's own: `name` inside it holds the input after WriteInput.
inline std::filesystem::path InputFolder() {
  static const std::filesystem::path folder = [] {
    std::filesystem::path path = std::filesystem::temp_directory_path() / ("mvf_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(path);
    return path;
  }();
  return folder;
}

inline std::filesystem::path WriteInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = InputFolder() / name;
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return file;
}

// Runs `read`; std::runtime_error (a clear error for bad input) is the expected way to fail.
template <typename Read>
void Expect(Read&& read) {
  try {
    read();
  } catch (const std::runtime_error&) {
  }
}

}  // namespace mvf::fuzz
