#pragma once

#include <cstddef>
#include <functional>
#include <string_view>

namespace mvf {

// Long stages report progress through this callback; library code never prints. `done` goes
// from 0 to `total` for one `stage`. The CLI turns it into a progress bar or plain lines. It may
// be called from worker threads, but never concurrently (callers serialise it).
using ProgressCallback =
    std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;

}  // namespace mvf
