#include "mvf/objects/dope_detector.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(DopeDetectorOptions, weights, normalization, max_height, device, decoding)

bool DopeDetectorOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(normalization == "imagenet" || normalization == "half", "normalization", normalization,
            "must be \"imagenet\" or \"half\"")
      .InRange("max_height", max_height, 64, 4096)
      .That(device == "cpu" || device == "cuda", "device", device, "must be \"cpu\" or \"cuda\"")
      .Part("decoding", decoding);
}

}  // namespace mvf
