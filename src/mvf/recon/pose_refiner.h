// Level 1's pose refiners, a registry (util/registry.h): the kinematic poses refined from the
// images, with the sparse points the stereo's depth ranges and source views come from. Built in:
// "mvfusion" (pose_refinement.h, the default) and "colmap" (colmap_backend.h, the COLMAP 3.8
// CLI, the reference); another joins as a file pair and one line in pose_refiner.cc.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/geometry/sift.h"
#include "mvf/io/capture.h"
#include "mvf/io/scene_model.h"
#include "mvf/recon/camera_mask.h"
#include "mvf/recon/view_selection.h"
#include "mvf/util/progress.h"
#include "mvf/util/registry.h"

namespace mvf {

struct PoseRefinerInput {
  const Capture& capture;               // frames, cameras, image names, kinematic poses
  const std::vector<cv::Mat>& images;   // decoded (CV_8UC3 BGR), in capture order
  const SharedSift* sift = nullptr;     // the run's shared SIFT passes (covering PoseRefinerImageSift)
  std::filesystem::path work_folder;    // where a refiner may keep files of its own (created on demand)
  ProgressCallback progress;
  // Each frame's number in the scan its notes speak of (empty: its position): a scan's keyframes
  // are refined as a capture of their own (scan_keyframes.h).
  std::vector<int> frame_numbers;
};

struct RefinedPoses {
  std::vector<Rigid3d> world_from_camera;  // refined, robot world frame, in capture order
  std::optional<Rigid3d> kinematic_camera_from_camera;  // the hand-eye offset, where estimated
  SparseVisibility visibility;             // sparse points with the frames observing each
  std::vector<std::pair<double, double>> depth_ranges;  // per frame (min, max) z; (0, 0) if none
  PointCloud sparse_points;                // coloured, for sparse_points.ply; may be empty
  // Per frame, in capture order: registered, or left out (at its kinematic pose) and why.
  std::vector<FrameRegistration> frames;
  std::optional<ScenePoseAccuracy> pose_accuracy;  // the priors' accuracy, where the refiner has priors
  // Where each frame sees the scene, not something rigid to the camera (a gripper, a backdrop
  // that turns with it) or what the capture's camera.mask excludes (recon/camera_mask.h).
  CameraMasks camera_masks;
  std::string summary;                     // one line for the run's report
};

class PoseRefiner {
 public:
  virtual ~PoseRefiner() = default;
  virtual std::string Name() const = 0;
  // Throws std::runtime_error naming the capture's scene.json and the problem when the images
  // and the kinematic poses cannot be reconciled (nothing matched, poses far off the priors).
  virtual RefinedPoses Refine(const PoseRefinerInput& input) const = 0;
};

using PoseRefinerRegistry = BackendRegistry<PoseRefiner>;

// The registry, with the built-in refiners added on first use.
PoseRefinerRegistry& PoseRefiners();

// What the chosen refiner asks of each image's SIFT pass (geometry/sift.h), from its options:
// nullopt for one that makes none (COLMAP's extracts its own).
std::optional<SiftRequest> PoseRefinerImageSift(const BackendChoice& refiner);

}  // namespace mvf
