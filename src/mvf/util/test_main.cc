#include <stdio.h>
#include <stdlib.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "mvf/util/testing.h"

namespace mvf::testing {

std::uint64_t TestSeed() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "";
  // FNV-1a: stable across runs and standard libraries, unlike std::hash.
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : name) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

std::string CommandOutput(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) throw std::runtime_error("cannot run: " + command);
  std::string text;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe.get())) > 0;) text.append(buffer, n);
  return text;
}

std::string ChromiumCommand(const std::filesystem::path& page, const std::string& arguments,
                            const std::filesystem::path& profile) {
  return "timeout 120 chromium --headless=new --no-sandbox --no-first-run --disable-dev-shm-usage --user-data-dir=" +
         profile.string() + " " + arguments + " 'file://" + std::filesystem::absolute(page).string() + "' 2>/dev/null";
}

std::string ChromiumDom(const std::filesystem::path& page, const std::string& arguments, const std::string& unfinished) {
  std::string dom;
  for (int attempt = 0; attempt < 3; ++attempt) {
    const ScopedTempDir profile;
    dom = CommandOutput(ChromiumCommand(page, arguments + " --dump-dom", profile.path()));
    if (dom.find(unfinished) == std::string::npos) break;
  }
  return dom;
}

std::string DivText(const std::string& dom, const std::string& id) {
  const std::string tag = "<div id=\"" + id + "\">";
  const std::size_t start = dom.find(tag);
  if (start == std::string::npos) return "";
  const std::size_t text = start + tag.size();
  return dom.substr(text, dom.find('<', text) - text);
}

ScopedTempDir::ScopedTempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "mvf_test_XXXXXX").string();
  const char* made = mkdtemp(pattern.data());
  if (!made) throw std::runtime_error("cannot create a temporary folder");
  path_ = made;
}

ScopedTempDir::~ScopedTempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace mvf::testing

int main(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("mvf-test"));
  spdlog::set_level(spdlog::level::warn);
  ::testing::InitGoogleMock(&argc, argv);
  return RUN_ALL_TESTS();
}
