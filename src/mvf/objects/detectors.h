// Level 3's detector choice: the textured-model detector (default, no training), DOPE (with
// weight files, in builds with libtorch) or detection files that any other detector wrote.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mvf/io/capture.h"
#include "mvf/objects/dope_detector.h"
#include "mvf/objects/keypoint_detector.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/textured_model_detector.h"
#include "mvf/util/options.h"

namespace mvf {

// The detectors: the textured-model detector, DOPE, detection files.
enum class DetectorKind { kTextured, kDope, kFiles };
MVF_DEFINE_ENUM_NAMES(DetectorKind, {DetectorKind::kTextured, "textured"}, {DetectorKind::kDope, "dope"},
                      {DetectorKind::kFiles, "files"});

struct ObjectDetectionOptions {
  DetectorKind detector = DetectorKind::kTextured;
  TexturedModelDetectorOptions textured;
  DopeDetectorOptions dope;
  // "files": the folder of per-frame detection files (io/detection_io.h), relative paths from
  // the working directory. A frame without a file has no detections.
  std::string detections;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ObjectDetectionOptions);

// What the chosen detector asks of each image's SIFT pass; nullopt when it uses none. A run
// that makes these passes for an earlier stage passes them to Detect.
std::optional<SiftRequest> ImageSiftRequest(const ObjectDetectionOptions& options);

// The chosen detector for `capture`'s known objects. Throws std::runtime_error for what cannot
// be loaded (DOPE weights, a detection folder that is missing or has no file for any frame) and
// for "dope" in a build without libtorch.
std::unique_ptr<KeypointDetector> MakeKeypointDetector(const ObjectDetectionOptions& options, const Capture& capture,
                                                       const std::vector<ObjectModel>& models);

}  // namespace mvf
