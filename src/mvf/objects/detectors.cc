#include "mvf/objects/detectors.h"

#include <stdexcept>

#include "mvf/io/detection_io.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(ObjectDetectionOptions, detector, textured, dope, detections)

bool ObjectDetectionOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("textured", textured)
      .Part("dope", dope)
      .That(detector != DetectorKind::kFiles || !detections.empty(), "detections", detections,
            "detector \"files\" needs a folder of detection files");
}

#ifndef MVF_WITH_DOPE
bool DopeAvailable() { return false; }

std::unique_ptr<KeypointDetector> MakeDopeDetector(const std::vector<ObjectModel>&, const DopeDetectorOptions&,
                                                   const std::filesystem::path&) {
  throw std::runtime_error(
      "objects.detector \"dope\": this build has no libtorch (install libtorch-dev and rebuild); "
      "use \"textured\" or \"files\"");
}
#endif

namespace {

// Detections read from one file per frame.
class FileDetector final : public KeypointDetector {
 public:
  FileDetector(const std::filesystem::path& folder, const Capture& capture, const std::vector<ObjectModel>& models)
      : folder_(folder) {
    if (!std::filesystem::is_directory(folder)) {
      throw std::runtime_error(folder.string() + ": no such folder of detection files");
    }
    bool any = false;
    for (const CaptureFrame& frame : capture.frames) {
      images_.push_back(frame.image);
      any |= std::filesystem::exists(DetectionFilePath(folder, frame.image));
    }
    if (!any) throw std::runtime_error(folder.string() + ": no detection file for any frame (expected e.g. " +
                                       DetectionFilePath(folder, images_.front()).filename().string() + ")");
    for (const ObjectModel& model : models) names_.push_back(model.name);
  }

  std::vector<CuboidDetection> Detect(std::size_t frame, const cv::Mat&, const Camera&, const SiftFeatures*) const override {
    THROW_CHECK(frame < images_.size());
    const std::filesystem::path file = DetectionFilePath(folder_, images_[frame]);
    if (!std::filesystem::exists(file)) return {};
    return ReadDetectionFile(file, names_);
  }

  std::string Name() const override { return "files"; }

 private:
  std::filesystem::path folder_;
  std::vector<std::string> images_;
  std::vector<std::string> names_;
};

}  // namespace

std::optional<SiftRequest> ImageSiftRequest(const ObjectDetectionOptions& options) {
  if (options.detector == DetectorKind::kTextured) return options.textured.ImageSift();
  return std::nullopt;
}

std::unique_ptr<KeypointDetector> MakeKeypointDetector(const ObjectDetectionOptions& options, const Capture& capture,
                                                       const std::vector<ObjectModel>& models) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  if (options.detector == DetectorKind::kFiles) return std::make_unique<FileDetector>(options.detections, capture, models);
  if (options.detector == DetectorKind::kDope) return MakeDopeDetector(models, options.dope, std::filesystem::current_path());
  return std::make_unique<TexturedModelDetector>(models, options.textured);
}

}  // namespace mvf
