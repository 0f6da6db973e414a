#include "mvf/cli/progress_display.h"

#include <unistd.h>

#include <cstdio>

namespace mvf {

ProgressDisplay::ProgressDisplay() : terminal_(isatty(fileno(stderr)) != 0) {}

void ProgressDisplay::operator()(std::string_view stage, std::size_t done, std::size_t total) {
  if (stage != stage_) {
    stage_ = stage;
    last_quarter_ = -1;
    start_ = std::chrono::steady_clock::now();
  }
  const double fraction = total > 0 ? static_cast<double>(done) / total : 1.0;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (terminal_) {
    constexpr int kWidth = 40;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r%-10s [%s%s] %zu/%zu %.1fs", stage_.c_str(), std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, ' ').c_str(), done, total, seconds);
    if (done >= total) std::fputc('\n', stderr);
    std::fflush(stderr);
    return;
  }
  const int quarter = static_cast<int>(fraction * 4);
  if (quarter != last_quarter_) {
    last_quarter_ = quarter;
    std::fprintf(stderr, "%s: %zu/%zu (%.1f s)\n", stage_.c_str(), done, total, seconds);
  }
}

}  // namespace mvf
