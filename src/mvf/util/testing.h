// Test helpers: a per-test reseeded RNG and matchers with explicit tolerances.
#pragma once

#include <cstdint>
#include <filesystem>

#include <Eigen/Core>
#include <gmock/gmock.h>

#include "mvf/util/random.h"

namespace mvf::testing {

// A seed derived from the running test's full name: every test starts from its own fixed seed,
// whatever ran before it.
std::uint64_t TestSeed();

// A fresh empty folder under the system temp dir, removed with everything in it on destruction.
class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Matches Eigen matrices elementwise within `tolerance` (same shape required).
MATCHER_P2(MatrixNear, expected, tolerance,
           "is within " + ::testing::PrintToString(tolerance) + " of the expected matrix") {
  if (arg.rows() != expected.rows() || arg.cols() != expected.cols()) {
    *result_listener << "shape " << arg.rows() << "x" << arg.cols();
    return false;
  }
  const double diff = (arg - expected).cwiseAbs().maxCoeff();
  *result_listener << "max abs difference " << diff;
  return diff <= tolerance;
}

}  // namespace mvf::testing
