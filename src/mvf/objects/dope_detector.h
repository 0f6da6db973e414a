// DOPE as a keypoint detector: one network per known object (as DOPE trains them), its weight
// file loaded by name, the image scaled to a height of at most 400 pixels (the keypoints are
// mapped back to the full image, which is scaling K with the image), both of DOPE's input
// normalisations, and DOPE's decoding. This header needs no libtorch; the detector exists in
// builds with it (DopeAvailable()), in a library of its own that is loaded when first made.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mvf/objects/dope_decoding.h"
#include "mvf/objects/keypoint_detector.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct DopeDetectorOptions {
  // Weight file per known object name (`.pth`, a dict of tensors; see objects/dope_network.h).
  std::map<std::string, std::string> weights;
  // "imagenet" (mean 0.485 0.456 0.406, std 0.229 0.224 0.225: the newer HOPE weights) or "half"
  // (mean and std 0.5: the original YCB weights).
  std::string normalization = "imagenet";
  int max_height = 400;  // images taller than this are scaled down to it, pixels, [64, 4096]
  std::string device = "cpu";  // "cpu", or "cuda" where libtorch was built with it
  DopeDecodingOptions decoding;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(DopeDetectorOptions);

// Whether this build has libtorch and so the DOPE detector.
bool DopeAvailable();

// Loads every weight file (paths relative to `base`). Objects without weights are not detected.
// Throws std::runtime_error naming the file for a weight file that does not load, for an object
// name that `models` lacks, and when this build has no libtorch.
std::unique_ptr<KeypointDetector> MakeDopeDetector(const std::vector<ObjectModel>& models,
                                                   const DopeDetectorOptions& options,
                                                   const std::filesystem::path& base);

}  // namespace mvf

// The entry point of the DOPE library (objects/dope_detector.cc), which MakeDopeDetector loads:
// C linkage, so that it is found by its name. Throws as MakeDopeDetector does.
extern "C" void MvfMakeDopeDetector(const std::vector<mvf::ObjectModel>& models,
                                    const mvf::DopeDetectorOptions& options, const std::filesystem::path& base,
                                    std::unique_ptr<mvf::KeypointDetector>* detector);
