#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

namespace mvf {

// Shows ProgressCallback reports on stderr: a redrawn bar on a terminal, plain lines (every 25%)
// otherwise, so logs stay readable.
class ProgressDisplay {
 public:
  ProgressDisplay();
  void operator()(std::string_view stage, std::size_t done, std::size_t total);

 private:
  bool terminal_;
  std::string stage_;
  int last_quarter_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mvf
