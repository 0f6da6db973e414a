#include "mvf/recon/pose_refiner.h"

#include <sstream>

#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/util/registry_json.h"

namespace mvf {

namespace {

std::string SceneJson(const Capture& capture) { return (capture.folder / "scene.json").string(); }

// Ours (pose_refinement.h): structure from motion anchored on the kinematic poses.
class OurPoseRefiner final : public PoseRefiner {
 public:
  explicit OurPoseRefiner(const PoseRefinementOptions& options) : options_(options) {}
  std::string Name() const override { return "mvfusion"; }

  RefinedPoses Refine(const PoseRefinerInput& input) const override {
    const Capture& capture = input.capture;
    PoseRefinementResult refined = RefinePoses(input.images, capture.Cameras(), capture.WorldFromCameras(),
                                               capture.pose_accuracy, options_, input.progress, input.sift,
                                               ReadCameraMask(capture), input.frame_numbers);
    if (refined.status != PoseRefinementResult::Status::kSuccess) {
      std::string message = SceneJson(capture) + ": pose refinement failed: " + refined.status_message;
      if (!refined.status_option.empty()) {
        // The option by its full key (this backend's name under pose_refiner), and how to set it.
        const std::string full_key = "pose_refiner." + Name() + "." + refined.status_option;
        const std::size_t at = message.find(refined.status_option);
        if (at != std::string::npos) message.replace(at, refined.status_option.size(), full_key);
        std::ostringstream value;
        value << refined.status_option_value;
        message += " (--config FILE with {\"pose_refiner\": {\"" + Name() + "\": {\"" + refined.status_option +
                   "\": " + value.str() + "}}})";
      }
      throw std::runtime_error(message);
    }
    ScenePoseAccuracy accuracy{refined.accuracy, refined.accuracy_stated ? "capture" : "estimated",
                               refined.estimated_accuracy, std::nullopt};
    if (const std::optional<PlacementAccuracy>& placement = refined.placement) {
      accuracy.placement = ScenePlacement{placement->median, placement->correlation, placement->independent_frames,
                                          std::nullopt, refined.placement_warning};
      if (options_.bundle_adjustment.estimate_hand_eye) accuracy.placement->hand_eye = placement->hand_eye;
    }
    std::string summary = refined.BriefReport();  // before the frames move out (it counts them)
    return {std::move(refined.world_from_camera), refined.kinematic_camera_from_camera, std::move(refined.visibility),
            std::move(refined.depth_ranges),      std::move(refined.sparse_points),      std::move(refined.frames),
            accuracy,                             std::move(refined.camera_masks),       std::move(summary)};
  }

 private:
  PoseRefinementOptions options_;
};

// The COLMAP 3.8 CLI's known-pose recipe (colmap_backend.h); one shared camera needed.
class ColmapPoseRefiner final : public PoseRefiner {
 public:
  explicit ColmapPoseRefiner(const ColmapBackendOptions& options) : options_(options) {}
  std::string Name() const override { return "colmap"; }

  RefinedPoses Refine(const PoseRefinerInput& input) const override {
    const Capture& capture = input.capture;
    std::vector<std::string> names;
    for (const CaptureFrame& frame : capture.frames) {
      if (frame.has_own_camera) {
        throw std::runtime_error(SceneJson(capture) + ": the COLMAP backend needs one shared camera, and a frame has its own");
      }
      names.push_back(frame.image);
    }
    ColmapBackendResult colmap = RefinePosesWithColmap(capture.folder, names, capture.camera, capture.WorldFromCameras(),
                                                       input.work_folder, options_);
    RefinedPoses refined;
    refined.frames.resize(names.size());
    for (std::size_t f = 0; f < names.size(); ++f) {
      if (colmap.registered[f]) continue;
      refined.frames[f].registered = false;
      refined.frames[f].note = "COLMAP did not register it";
    }
    refined.depth_ranges = DepthRangesFromSparsePoints(colmap.world_from_camera, colmap.visibility);
    refined.world_from_camera = std::move(colmap.world_from_camera);
    refined.visibility = std::move(colmap.visibility);
    std::ostringstream summary;
    summary << colmap.num_registered << " frames registered in " << colmap.seconds << " s";
    refined.summary = summary.str();
    return refined;
  }

 private:
  ColmapBackendOptions options_;
};

}  // namespace

PoseRefinerRegistry& PoseRefiners() {
  static PoseRefinerRegistry registry = [] {
    PoseRefinerRegistry refiners("pose refiner");
    // One line per built-in refiner.
    AddBackend<PoseRefinementOptions>(&refiners, "mvfusion",
                                      "structure from motion anchored on the kinematic poses (ours)",
                                      {[](const PoseRefinementOptions& o) -> std::unique_ptr<PoseRefiner> {
                                        return std::make_unique<OurPoseRefiner>(o);
                                      }});
    AddBackend<ColmapBackendOptions>(&refiners, "colmap", "the COLMAP 3.8 CLI's known-pose recipe (the reference)",
                                     {[](const ColmapBackendOptions& o) -> std::unique_ptr<PoseRefiner> {
                                       return std::make_unique<ColmapPoseRefiner>(o);
                                     }});
    return refiners;
  }();
  return registry;
}

std::optional<SiftRequest> PoseRefinerImageSift(const BackendChoice& refiner) {
  if (const std::optional<PoseRefinementOptions> ours = ChosenOptionsIf<PoseRefinementOptions>(refiner)) {
    return ours->features.Sift();
  }
  return std::nullopt;
}

}  // namespace mvf
