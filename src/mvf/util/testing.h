// Test helpers: a per-test reseeded RNG and matchers with explicit tolerances.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <gmock/gmock.h>

#include "mvf/util/random.h"

namespace mvf::testing {

// A seed derived from the running test's full name: every test starts from its own fixed seed,
// whatever ran before it.
std::uint64_t TestSeed();

// What `command` (run by the shell) prints on its standard output, for tests that read our files
// back with an independent tool.
std::string CommandOutput(const std::string& command);

// The shell command that runs headless Chromium (Debian's `chromium`, installed by scripts/setup)
// on the file `page` (a #fragment may follow its name) with `arguments`, its profile in `profile`,
// its messages discarded.
std::string ChromiumCommand(const std::filesystem::path& page, const std::string& arguments,
                            const std::filesystem::path& profile);

// The DOM headless Chromium dumps after loading
// `page` with `arguments` (for example --virtual-time-budget=5000). Virtual time does not wait
// for work off the page's main thread (a texture's image decoding in three.js's GLTFLoader), so
// on a loaded machine the dump can come before the page's scripts finish: while the DOM still
// holds `unfinished`, Chromium runs again, three times at most. Empty when Chromium fails.
std::string ChromiumDom(const std::filesystem::path& page, const std::string& arguments, const std::string& unfinished);

// The text of the first `<div id="ID">` in `dom` up to the next tag; empty when there is none.
std::string DivText(const std::string& dom, const std::string& id);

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

// Matches a Rigid3d within `max_rotation_deg` (angle of the relative rotation) and
// `max_translation_m` (distance of the translations).
MATCHER_P3(Rigid3dNear, expected, max_rotation_deg, max_translation_m,
           "is within " + ::testing::PrintToString(max_rotation_deg) + " deg and " +
               ::testing::PrintToString(max_translation_m) + " m of the expected pose") {
  const double rotation_deg = arg.rotation.angularDistance(expected.rotation) * 180.0 / M_PI;
  const double translation_m = (arg.translation - expected.translation).norm();
  *result_listener << "rotation differs by " << rotation_deg << " deg, translation by " << translation_m << " m";
  return rotation_deg <= max_rotation_deg && translation_m <= max_translation_m;
}

}  // namespace mvf::testing
