// Level 3's keypoint detectors, a registry (util/registry.h): "textured" (the textured-model
// detector, default, no training), "dope" (DOPE's network, with weight files, in builds with
// libtorch) and "files" (detection files that any other detector wrote). A detector is made for
// a capture's known objects.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mvf/geometry/sift.h"
#include "mvf/io/capture.h"
#include "mvf/objects/keypoint_detector.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"
#include "mvf/util/registry.h"

namespace mvf {

using KeypointDetectorRegistry =
    BackendRegistry<KeypointDetector, const Capture& /*capture*/, const std::vector<ObjectModel>& /*models*/>;

// The registry, with the built-in detectors added on first use. Making a detector throws
// std::runtime_error for what cannot be loaded (DOPE weights, a detection folder that is missing
// or has no file for any frame; "dope" in a build without libtorch).
KeypointDetectorRegistry& KeypointDetectors();

// "files": the folder of per-frame detection files (io/detection_io.h), a relative path from
// the working directory. A frame without a file has no detections.
struct DetectionFilesOptions {
  std::string folder;  // must be given
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(DetectionFilesOptions);

// Throws what making the chosen detector for `capture` would, where its options alone tell: DOPE
// weights for an object the capture lacks or a weight file that is not there ("dope" in a build
// without libtorch), a detection folder that is missing or holds no file of any frame. `run` asks
// before any level, so that a mistake in Level 3's options does not stop the run after Level 1.
void CheckDetectorInputs(const BackendChoice& detector, const Capture& capture);

// What the chosen detector (a choice of KeypointDetectors()) asks of each image's SIFT pass;
// nullopt when it uses none. A run that makes these passes for an earlier stage passes them to
// Detect.
std::optional<SiftRequest> ImageSiftRequest(const BackendChoice& detector);

}  // namespace mvf
