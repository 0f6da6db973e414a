// The reference pose refiner: the real COLMAP 3.8 CLI (CPU) with the known-pose recipe of
// docs/references.md (features, matching, point_triangulator on the kinematic poses, bundle_adjuster
// with intrinsics fixed), realigned to the kinematic camera centres by a similarity (COLMAP's
// gauge keeps neither the world frame nor the scale exactly).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/options.h"

namespace mvf {

// COLMAP's feature matcher: every pair, or each image with its `sequential_overlap` successors.
enum class ColmapMatcher { kExhaustive, kSequential };
MVF_DEFINE_ENUM_NAMES(ColmapMatcher, {ColmapMatcher::kExhaustive, "exhaustive"}, {ColmapMatcher::kSequential, "sequential"});

struct ColmapBackendOptions {
  std::string executable = "colmap";  // found on PATH unless a path is given
  ColmapMatcher matcher = ColmapMatcher::kExhaustive;
  int sequential_overlap = 10;         // frames each frame is matched with (sequential), >= 1
  int num_threads = 0;                 // 0 = all cores
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ColmapBackendOptions);

struct ColmapBackendResult {
  std::vector<Rigid3d> world_from_camera;  // refined; kinematic for frames COLMAP left out
  SparseVisibility visibility;             // COLMAP's points, realigned, with the frames of their tracks
  std::vector<bool> registered;            // per frame: in COLMAP's model
  int num_registered = 0;                  // frames in COLMAP's model
  double seconds = 0;
};

// True when `executable` runs (`colmap help` exits 0).
bool ColmapAvailable(const std::string& executable = "colmap");

// Runs COLMAP in `workspace` (created; its logs stay there) on the images `image_root`/names[i]
// with one shared `camera` and the kinematic poses. Throws std::runtime_error naming the
// COLMAP command and the tail of its log when a step fails.
ColmapBackendResult RefinePosesWithColmap(const std::filesystem::path& image_root, const std::vector<std::string>& names,
                                          const Camera& camera, const std::vector<Rigid3d>& kinematic_world_from_camera,
                                          const std::filesystem::path& workspace, const ColmapBackendOptions& options);

}  // namespace mvf
