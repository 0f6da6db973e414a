#include "mvf/import/capture_folder.h"

#include <stdexcept>
#include <unistd.h>

namespace mvf {

void WriteCaptureFolder(const std::filesystem::path& out,
                        const std::function<Capture(const std::filesystem::path& staging)>& fill) {
  namespace fs = std::filesystem;
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
    throw std::runtime_error(out.string() + ": already exists (an importer makes a new capture folder)");
  }
  const fs::path target = fs::absolute(out).lexically_normal();
  const fs::path staging = target.string() + ".importing-" + std::to_string(getpid());
  fs::remove_all(staging);
  fs::create_directories(staging);
  try {
    Capture capture = fill(staging);
    capture.folder = staging;
    WriteCapture(capture);
    ReadCapture(staging);  // every image decodes and has its camera's size
    if (fs::exists(target)) fs::remove(target);  // the empty folder checked above
    fs::rename(staging, target);
  } catch (const std::runtime_error& error) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    // A check of the written capture names a file of the staging folder: say where it was going.
    const std::string text = error.what(), from = staging.string();
    std::string message;
    std::size_t start = 0;
    for (std::size_t at; (at = text.find(from, start)) != std::string::npos; start = at + from.size()) {
      message += text.substr(start, at - start) + target.string();
    }
    throw std::runtime_error(message + text.substr(start));
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

}  // namespace mvf
