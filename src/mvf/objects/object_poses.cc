#include "mvf/objects/object_poses.h"

#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(ObjectPosesOptions, detection, fusion)

bool ObjectPosesOptions::Check(std::string* why) const {
  return OptionChecks(why).Part("detection", detection).Part("fusion", fusion);
}

std::string ObjectPosesResult::BriefReport() const {
  std::size_t count = 0;
  for (const auto& frame : detections) count += frame.size();
  std::ostringstream out;
  out << count << " detections (" << detector << ", setup " << setup_s << " s, " << detection_s << " s), "
      << fusion.BriefReport();
  return out.str();
}

ObjectPosesResult EstimateObjectPoses(const Capture& capture, const std::vector<ObjectModel>& models,
                                      const std::vector<cv::Mat>& images, const std::vector<Rigid3d>& world_from_camera,
                                      const std::vector<bool>& use_frame, const ObjectPosesOptions& options, const ProgressCallback& progress,
                                      const SharedSift* sift) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  const std::size_t n = capture.frames.size();
  THROW_CHECK(images.size() == n && world_from_camera.size() == n && (sift == nullptr || sift->size() == n));
  THROW_CHECK(use_frame.empty() || use_frame.size() == n);
  ObjectPosesResult result;
  Timer timer;
  const std::unique_ptr<KeypointDetector> detector =
      KeypointDetectors().Make(options.detection.backend(), options.detection.ChosenOptions(), capture, models);
  result.detector = detector->Name();
  result.setup_s = timer.ElapsedSeconds();
  timer.Restart();
  result.detections.resize(n);
  const bool wants_sift = ImageSiftRequest(options.detection).has_value();
  std::size_t done = 0;
  std::mutex progress_mutex;
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t f) {
    if (use_frame.empty() || use_frame[f]) {
      // A pass is only made for a detector that uses it.
      const SiftFeatures* features = sift && wants_sift ? &sift->Frame(f) : nullptr;
      result.detections[f] = detector->Detect(f, images[f], capture.frames[f].camera, features);
    }
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress("detection", done, n);
  });
  result.detection_s = timer.ElapsedSeconds();
  std::vector<DetectionView> views(n);
  for (std::size_t f = 0; f < n; ++f) views[f] = {capture.frames[f].camera, world_from_camera[f], result.detections[f]};
  result.fusion = FusePoses(views, models, options.fusion);
  result.fusion_s = result.fusion.time_s;
  return result;
}

}  // namespace mvf
