#include "mvf/objects/dope_detector.h"

namespace mvf {

bool DopeDetectorOptions::Check(std::string* why) const {
  if (normalization != "imagenet" && normalization != "half") {
    return *why = "normalization must be \"imagenet\" or \"half\"", false;
  }
  if (max_height < 64 || max_height > 4096) return *why = "max_height must be in [64, 4096]", false;
  if (device != "cpu" && device != "cuda") return *why = "device must be \"cpu\" or \"cuda\"", false;
  std::string decoding_why;
  if (!decoding.Check(&decoding_why)) return *why = "decoding: " + decoding_why, false;
  return true;
}

}  // namespace mvf
