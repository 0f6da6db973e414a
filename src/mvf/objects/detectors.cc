#include "mvf/objects/detectors.h"

#include <dlfcn.h>

#include <algorithm>
#include <stdexcept>

#include "mvf/io/detection_io.h"
#include "mvf/io/file_stamp.h"
#include "mvf/objects/dope_detector.h"
#include "mvf/objects/textured_model_detector.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/registry_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(DetectionFilesOptions, folder)

bool DetectionFilesOptions::Check(std::string* why) const {
  return OptionChecks(why).That(!folder.empty(), "folder", folder, "detector \"files\" needs a folder of detection files");
}

#ifdef MVF_DOPE_LIBRARY
bool DopeAvailable() { return true; }

// The DOPE detector lives in a library of its own that links libtorch (src/mvf/CMakeLists.txt
// says why), loaded on the first DOPE detector a run makes and kept for the process's lifetime
// (libtorch does not support being unloaded). It is found by its file name through the program's
// run path, which points at the build tree or at the installed plugin (cmake/install.cmake).
std::unique_ptr<KeypointDetector> MakeDopeDetector(const std::vector<ObjectModel>& models,
                                                   const DopeDetectorOptions& options,
                                                   const std::filesystem::path& base) {
  using Make = decltype(&MvfMakeDopeDetector);
  static const Make make = [] {
    void* library = dlopen(MVF_DOPE_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      throw std::runtime_error(std::string("objects.detection \"dope\": cannot load the DOPE plugin (installed in "
                                           "lib/mvfusion/; on Debian the package mvfusion-dope): ") + dlerror());
    }
    void* symbol = dlsym(library, "MvfMakeDopeDetector");
    if (symbol == nullptr) {
      throw std::runtime_error(std::string("objects.detection \"dope\": ") + MVF_DOPE_LIBRARY +
                               " has no MvfMakeDopeDetector");
    }
    return reinterpret_cast<Make>(symbol);
  }();
  std::unique_ptr<KeypointDetector> detector;
  make(models, options, base, &detector);
  return detector;
}
#else
bool DopeAvailable() { return false; }

std::unique_ptr<KeypointDetector> MakeDopeDetector(const std::vector<ObjectModel>&, const DopeDetectorOptions&,
                                                   const std::filesystem::path&) {
  throw std::runtime_error(
      "objects.detection \"dope\": this build has no libtorch (install libtorch-dev and rebuild); "
      "use \"textured\" or \"files\"");
}
#endif

namespace {

// A folder of detection files that can serve `capture`: it exists and holds a file of a frame.
void CheckDetectionFolder(const std::filesystem::path& folder, const Capture& capture) {
  if (!std::filesystem::is_directory(folder)) {
    throw std::runtime_error(folder.string() + ": no such folder of detection files");
  }
  for (const CaptureFrame& frame : capture.frames) {
    if (std::filesystem::exists(DetectionFilePath(folder, frame.image))) return;
  }
  throw std::runtime_error(folder.string() + ": no detection file for any frame (expected e.g. " +
                           DetectionFilePath(folder, capture.frames.front().image).filename().string() + ")");
}

// Detections read from one file per frame.
class FileDetector final : public KeypointDetector {
 public:
  FileDetector(const std::filesystem::path& folder, const Capture& capture, const std::vector<ObjectModel>& models)
      : folder_(folder) {
    CheckDetectionFolder(folder, capture);
    for (const CaptureFrame& frame : capture.frames) images_.push_back(frame.image);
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

// The path, size and time of every file under `folder` (or of the folder when it is missing).
std::string FolderStamp(const std::filesystem::path& folder) {
  std::vector<std::string> stamps;
  if (std::filesystem::is_directory(folder)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder)) stamps.push_back(FileStamp(entry.path()));
    std::sort(stamps.begin(), stamps.end());
  }
  std::string stamp = folder.string();
  for (const std::string& s : stamps) stamp += "\n" + s;
  return stamp;
}

}  // namespace

KeypointDetectorRegistry& KeypointDetectors() {
  static KeypointDetectorRegistry registry = [] {
    KeypointDetectorRegistry detectors("keypoint detector");
    KeypointDetectorRegistry* r = &detectors;
    // One line per built-in detector.
    AddBackend<TexturedModelDetectorOptions>(
        r, "textured", "SIFT against rendered templates of each textured model, PnP-RANSAC (no training)",
        {[](const TexturedModelDetectorOptions& o, const Capture&, const std::vector<ObjectModel>& models)
             -> std::unique_ptr<KeypointDetector> { return std::make_unique<TexturedModelDetector>(models, o); }});
    AddBackend<DopeDetectorOptions>(
        r, "dope", "DOPE's network with one weight file per object (builds with libtorch)",
        {[](const DopeDetectorOptions& o, const Capture&, const std::vector<ObjectModel>& models) {
          return MakeDopeDetector(models, o, std::filesystem::current_path());
        }},
        {[](const DopeDetectorOptions& o) {
          std::string stamp;
          for (const auto& [name, file] : o.weights) stamp += FileStamp(file) + "\n";
          return stamp;
        }});
    AddBackend<DetectionFilesOptions>(
        r, "files", "per-frame detection files of any other detector (docs/formats.md)",
        {[](const DetectionFilesOptions& o, const Capture& capture, const std::vector<ObjectModel>& models)
             -> std::unique_ptr<KeypointDetector> { return std::make_unique<FileDetector>(o.folder, capture, models); }},
        {[](const DetectionFilesOptions& o) { return FolderStamp(o.folder); }});
    return detectors;
  }();
  return registry;
}

void CheckDetectorInputs(const BackendChoice& detector, const Capture& capture) {
  if (const std::optional<DopeDetectorOptions> dope = ChosenOptionsIf<DopeDetectorOptions>(detector)) {
    if (!DopeAvailable()) MakeDopeDetector({}, *dope, {});  // throws: says what the build lacks
    for (const auto& [name, file] : dope->weights) {
      const bool known = std::any_of(capture.objects.begin(), capture.objects.end(),
                                     [&](const KnownObject& object) { return object.name == name; });
      if (!known) throw std::runtime_error("objects.dope.weights: '" + name + "' is not a known object of the capture");
      if (!std::filesystem::is_regular_file(file)) {
        throw std::runtime_error(file + ": cannot open the DOPE weight file (objects.detection.dope.weights." + name + ")");
      }
    }
  } else if (const std::optional<DetectionFilesOptions> files = ChosenOptionsIf<DetectionFilesOptions>(detector)) {
    CheckDetectionFolder(files->folder, capture);
  }
}

std::optional<SiftRequest> ImageSiftRequest(const BackendChoice& detector) {
  // The textured detector's features come from the run's shared SIFT passes (geometry/sift.h).
  if (const std::optional<TexturedModelDetectorOptions> textured = ChosenOptionsIf<TexturedModelDetectorOptions>(detector)) {
    return textured->ImageSift();
  }
  return std::nullopt;
}

}  // namespace mvf
