#include "mvf/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace mvf {

namespace {

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  // Built with append rather than operator+ chains, which trip GCC 12's -Wrestrict false positive.
  std::string name(".");
  name.append(path.filename().string())
      .append(".tmp")
      .append(std::to_string(getpid()))
      .append("_")
      .append(std::to_string(counter++))
      .append(path.extension().string());
  return path.parent_path() / name;
}

void CreateParent(const std::filesystem::path& path) {
  const std::filesystem::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code error;
  std::filesystem::create_directories(parent, error);
  if (error) {
    throw std::runtime_error(parent.string() + ": cannot create folder: " + error.message());
  }
}

void RenameInto(const std::filesystem::path& temporary, const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw std::runtime_error(path.string() + ": cannot write: " + error.message());
  }
}

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  WriteViaTemporary(path, [bytes](const std::filesystem::path& temporary) {
    std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
    stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    stream.close();
    return static_cast<bool>(stream);
  });
}

void WriteJsonAtomically(const std::filesystem::path& path, const nlohmann::json& json) {
  WriteFileAtomically(path, json.dump(1) + "\n");
}

void WriteViaTemporary(const std::filesystem::path& path,
                       const std::function<bool(const std::filesystem::path&)>& write) {
  CreateParent(path);
  const std::filesystem::path temporary = TemporaryPathFor(path);
  bool written = false;
  try {
    written = write(temporary);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  if (!written || !std::filesystem::exists(temporary)) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error(path.string() + ": cannot write (disk full or no permission?)");
  }
  RenameInto(temporary, path);
}

std::string ReadFileToString(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw std::runtime_error(path.string() + ": cannot open file");
  std::ostringstream contents;
  contents << stream.rdbuf();
  if (stream.bad()) throw std::runtime_error(path.string() + ": cannot read file");
  return contents.str();
}

}  // namespace mvf
