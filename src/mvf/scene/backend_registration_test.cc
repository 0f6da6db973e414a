// A backend added from outside the project's sources: a keypoint detector registered by this
// test binary (its options struct, their binding and its registration are all here) and run
// through the whole pipeline by name, as a user's own detector would be.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/io/groundtruth.h"
#include "mvf/objects/detectors.h"
#include "mvf/scene/pipeline.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/options_json.h"
#include "mvf/util/registry_json.h"
#include "mvf/util/testing.h"

namespace mvf {

// The detector's options, bound as every options struct is (util/options.h).
struct TruthDetectorOptions {
  double confidence = 0.9;  // of every keypoint, (0, 1]
  bool Check(std::string* why) const { return OptionChecks(why).InOpenClosed("confidence", confidence, 0.0, 1.0); }
};
MVF_DEFINE_OPTIONS_JSON(TruthDetectorOptions, confidence)

namespace {

// The true cuboid keypoints of every known object in view, from the generator's ground truth:
// a perfect detector, so that the fused poses are as good as the camera poses allow.
class TruthDetector final : public KeypointDetector {
 public:
  TruthDetector(const TruthDetectorOptions& options, const Capture& capture, const std::vector<ObjectModel>& models)
      : options_(options), models_(models),
        truth_(ReadGroundTruth(capture.folder / "groundtruth.json", capture.frames.size())) {}

  std::vector<CuboidDetection> Detect(std::size_t frame, const cv::Mat&, const Camera& camera,
                                      const SiftFeatures*) const override {
    std::vector<CuboidDetection> detections;
    const Rigid3d camera_from_world = truth_.world_from_camera[frame].Inverse();
    for (const GroundTruthObject& object : truth_.objects) {
      const auto model = std::find_if(models_.begin(), models_.end(), [&](const ObjectModel& m) { return m.name == object.name; });
      CuboidDetection detection;
      detection.object = object.name;
      bool in_front = true;
      for (int k = 0; k < kNumCuboidKeypoints; ++k) {
        const Eigen::Vector3d p = camera_from_world * (object.world_from_object * model->keypoints[k]);
        in_front &= p.z() > 0;
        detection.keypoints_px[k] = camera.Project(p);
        detection.confidence[k] = options_.confidence;
      }
      if (in_front) detections.push_back(detection);
    }
    return detections;
  }

  std::string Name() const override { return "truth"; }

 private:
  TruthDetectorOptions options_;
  const std::vector<ObjectModel>& models_;
  GroundTruth truth_;
};

TEST(BackendRegistration, ADetectorRegisteredOutsideRunsThroughThePipeline) {
  // The one registration line (once per process: --gtest_repeat runs the test again).
  if (!KeypointDetectors().Has("truth")) {
    AddBackend<TruthDetectorOptions>(
        &KeypointDetectors(), "truth", "the generator's true keypoints (tests only)",
        {[](const TruthDetectorOptions& o, const Capture& capture, const std::vector<ObjectModel>& models)
             -> std::unique_ptr<KeypointDetector> { return std::make_unique<TruthDetector>(o, capture, models); }});
  }
  EXPECT_THROW(AddBackend<TruthDetectorOptions>(&KeypointDetectors(), "truth", "twice", {}), std::logic_error);

  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.num_frames = 8;
  synth.width = 320;
  synth.height = 240;
  synth.supersampling = 1;
  synth.surface_spacing = 0.01;
  Synthesize(synth, dir.path() / "capture", false);
  // Chosen, and its options set, as a --config file does.
  const PipelineOptions options = PipelineOptionsFromJson(
      nlohmann::json::parse(R"({"levels": [3], "objects": {"detection": {"backend": "truth", "truth": {"confidence": 0.8}}}})"),
      "config.json");
  EXPECT_EQ(PipelineOptionsToJson(options)["objects"]["detection"]["truth"]["confidence"], 0.8);
  const PipelineResult result = RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  ASSERT_TRUE(result.objects);
  EXPECT_EQ(result.objects->detector, "truth");

  // The kinematic poses (Level 3 alone) are off by the generator's pose noise (0.3 deg, 3 mm per
  // axis): the fused objects are within a few millimetres of the truth.
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", synth.num_frames);
  ASSERT_EQ(result.model.objects.size(), truth.objects.size());
  for (const SceneObject& object : result.model.objects) {
    const auto true_object = std::find_if(truth.objects.begin(), truth.objects.end(),
                                          [&](const GroundTruthObject& t) { return t.name == object.name; });
    ASSERT_NE(true_object, truth.objects.end());
    EXPECT_LT((object.world_from_object.translation - true_object->world_from_object.translation).norm(), 0.01)
        << object.name;
  }
  // A bad option of the registered backend is named with its full key.
  std::string why;
  PipelineOptions bad = options;
  bad.objects.detection.SetOptions("truth", {{"confidence", 2.0}});
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_EQ(why, "objects.detection.truth.confidence = 2: must be in (0, 1]");
}

}  // namespace
}  // namespace mvf
