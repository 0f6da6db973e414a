#include "mvf/scene/pipeline_options.h"

#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/objects/detectors.h"
#include "mvf/objects/dope_decoding.h"
#include "mvf/recon/colmap_backend.h"
#include "mvf/recon/depth_estimator.h"
#include "mvf/recon/pose_refiner.h"
#include "mvf/scene/level_stage.h"
#include "mvf/shapes/multiview_voting.h"
#include "mvf/shapes/segmenters.h"
#include "mvf/synth/layout.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/options_json.h"
#include "mvf/util/registry_json.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Every choice name of the options' enums and registries, from their own tables: a string leaf
// that is a choice takes another one of these (any other string would not read back).
std::vector<std::string> ChoiceNames() {
  std::vector<std::string> names;
  for (const std::vector<std::string>& table :
       {EnumNameList<ColmapMatcher>(), EnumNameList<VotingMethod>(), EnumNameList<DopeDecodingOptions::Refinement>(),
        EnumNameList<Clutter>(), PoseRefiners().Names(), DepthEstimators().Names(), PrimitiveSegmenters().Names(),
        KeypointDetectors().Names()}) {
    names.insert(names.end(), table.begin(), table.end());
  }
  return names;
}

// Maps with free keys (empty objects in the defaults) gain one.
nlohmann::json FillFreeMaps(const nlohmann::json& json) {
  if (json.is_object() && json.empty()) return {{"extra", "value"}};
  if (!json.is_structured()) return json;
  nlohmann::json out = json;
  for (auto& [key, value] : out.items()) value = FillFreeMaps(value);
  return out;
}

// `json` with every leaf changed so that `reads` still accepts it: numbers grow, booleans flip,
// strings change (a choice becomes another choice of the same enum: the first name it reads).
nlohmann::json Perturbed(const nlohmann::json& json, const std::function<bool(const nlohmann::json&)>& reads) {
  nlohmann::json leaves = FillFreeMaps(json).flatten();
  for (auto& [pointer, value] : leaves.items()) {
    if (value.is_boolean()) {
      value = !value.get<bool>();
    } else if (value.is_number_unsigned()) {
      value = value.get<std::uint64_t>() + 1;
    } else if (value.is_number_integer()) {
      value = value.get<std::int64_t>() + 1;
    } else if (value.is_number_float()) {
      value = value.get<double>() * 1.5 + 0.25;
    } else if (value.is_string()) {
      std::vector<std::string> candidates = {value.get<std::string>() + "_changed"};
      const std::vector<std::string> choices = ChoiceNames();
      candidates.insert(candidates.end(), choices.begin(), choices.end());
      for (const std::string& candidate : candidates) {
        if (candidate == value.get<std::string>()) continue;
        nlohmann::json trial = FillFreeMaps(json);
        trial[nlohmann::json::json_pointer(pointer)] = candidate;
        if (!reads(trial)) continue;
        value = candidate;
        break;
      }
    }
  }
  return leaves.unflatten();
}

// Every field of T and of every struct inside it is bound: a value other than its default at
// every leaf reads and writes back unchanged (a field read but not written, or written under
// another key, would not), and no key is lost.
template <class T>
void ExpectEveryFieldRoundTrips(const T& defaults) {
  const nlohmann::json original = defaults;
  const nlohmann::json perturbed = Perturbed(original, [](const nlohmann::json& json) {
    try {
      (void)json.get<T>();
      return true;
    } catch (const std::exception&) {
      return false;
    }
  });
  const nlohmann::json original_leaves = original.flatten(), perturbed_leaves = perturbed.flatten();
  for (const auto& [pointer, value] : original_leaves.items()) {
    if (!value.is_null()) {
      EXPECT_NE(perturbed_leaves.value(pointer, nlohmann::json()), value) << pointer;
    }
  }
  T read;
  ASSERT_NO_THROW(read = perturbed.get<T>()) << perturbed.dump(2);
  EXPECT_EQ(nlohmann::json(read), perturbed);
}

TEST(PipelineOptions, EveryFieldRoundTripsThroughJson) {
  ExpectEveryFieldRoundTrips(PipelineOptions());
}

TEST(PipelineOptions, SynthOptionsRoundTripThroughJsonToo) {
  SynthOptions options;
  options.models.emplace_back();  // the list's element type too
  ExpectEveryFieldRoundTrips(options);
}

TEST(PipelineOptions, FreeSpaceTestIsAnOptionOfTheRun) {
  const PipelineOptions options = PipelineOptionsFromJson(
      nlohmann::json::parse(R"({"shapes": {"refinement": {"free_space_views": 0, "max_free_space_share": 0.5}}})"),
      "config.json");
  EXPECT_EQ(options.shapes.refinement.free_space_views, 0);
  EXPECT_EQ(options.shapes.refinement.max_free_space_share, 0.5);
  EXPECT_EQ(options.shapes.refinement.free_space_tolerance, DepthRefinementOptions().free_space_tolerance);
  const nlohmann::json written = PipelineOptionsToJson(options);
  EXPECT_EQ(written["shapes"]["refinement"]["free_space_views"], 0);
}

TEST(PipelineOptions, ChecksNameTheFullKeyAndTheValue) {
  PipelineOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.shapes.refinement.free_space_views = -1;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "shapes.refinement.free_space_views = -1: must be >= 0");
  options = PipelineOptions();
  options.pose_refiner.SetOptions("mvfusion", {{"bundle_adjustment", {{"loss_scale_px", 0}}}});
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "pose_refiner.mvfusion.bundle_adjustment.loss_scale_px = 0: must be > 0");
  options = PipelineOptions();
  options.objects.fusion.xmeans.max_clusters = 100;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "objects.fusion.xmeans.max_clusters = 100: must be in [1, 64]");
  options = PipelineOptions();
  options.dense.stereo.SetOptions("plane_sweep", {{"interval_ratios", {4, 2}}});
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "dense.stereo.plane_sweep.interval_ratios = [4, 2]: must have one ratio per stage of num_hypotheses");
  options = PipelineOptions();
  options.objects.detector = "shapes";
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "objects.detector = \"shapes\": must be \"combined\", \"keypoints\" or \"shape\"");
  options = PipelineOptions();
  options.objects.shape.point_pairs.angle_bins = 4;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "objects.shape.point_pairs.angle_bins = 4: must be in [6, 180]");
}

TEST(PipelineOptions, RejectsBadLevelsUnknownKeysAndUnknownChoices) {
  PipelineOptions options;
  std::string why;
  options.levels = {1, 1};
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "levels = [1, 1]: must be distinct values among 1, 2, 3");
  options.levels = {4};
  EXPECT_FALSE(options.Check(nullptr));
  EXPECT_THROW(PipelineOptionsFromJson({{"level", {1}}}, "config.json"), std::runtime_error);
  EXPECT_EQ(PipelineOptionsFromJson({{"levels", {2}}}, "config.json").levels, std::vector<int>{2});
  const PipelineOptions colmapp = PipelineOptionsFromJson({{"pose_refiner", {{"backend", "colmapp"}}}}, "config.json");
  EXPECT_FALSE(colmapp.Check(&why));
  EXPECT_EQ(why, "pose_refiner.backend = \"colmapp\": not a pose refiner (one of: mvfusion, colmap)");
  EXPECT_THROW(PipelineOptionsFromJson({{"pose_refiner", {{"colmapp", nlohmann::json::object()}}}}, "config.json"),
               std::runtime_error);
  EXPECT_EQ(PipelineOptionsFromJson({{"pose_refiner", {{"backend", "colmap"}}}}, "config.json").pose_refiner.backend(),
            "colmap");
  // Maps with free keys load; their values are still checked by type.
  const nlohmann::json dope = {{"objects", {{"detection", {{"dope", {{"weights", {{"Ketchup", "k.pth"}}}}}}}}}};
  EXPECT_EQ(PipelineOptionsFromJson(dope, "config.json").objects.detection.Options("dope")["weights"]["Ketchup"], "k.pth");
}

// Options set through SetOptions (the CLI's flags, tests, programs) are checked against the
// backend's keys as --config's are: a misspelt key was once kept and silently ignored.
TEST(PipelineOptions, SetOptionsRejectsAMisspeltKeyOfAnyBackend) {
  PipelineOptions options;
  const auto error_of = [](const std::function<void()>& set) -> std::string {
    try {
      set();
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(error_of([&] { options.objects.detection.SetOptions("dope", {{"wieghts", nlohmann::json::object()}}); }),
            "keypoint detector 'dope': unknown option 'wieghts'");
  EXPECT_EQ(error_of([&] { options.pose_refiner.SetOptions("mvfusion", {{"camera_mask", {{"tresh", 1}}}}); }),
            "pose refiner 'mvfusion': unknown option 'camera_mask.tresh'");
  EXPECT_EQ(error_of([&] { options.shapes.segmentation.SetOptions("geometric", {{"min_heigth_m", 0.02}}); }),
            "primitive segmenter 'geometric': unknown option 'min_heigth_m'");
  EXPECT_EQ(error_of([&] { options.objects.detection.SetOptions("dope", {{"weights", {{"AnyName", "a.pth"}}}}); }), "");
  EXPECT_THROW(PipelineOptionsFromJson({{"dense", {{"stereo", {{"plane_sweep", {{"windw", 3}}}}}}}}, "config.json"),
               std::runtime_error);
}

// A segmenter that reads a file: its stamp is the file's text.
struct StampedSegmenterOptions {
  std::string file;
  bool Check(std::string*) const { return true; }
};
MVF_DEFINE_OPTIONS_JSON(StampedSegmenterOptions, file)

// Each level's cache key covers the files of every backend chosen in its options (Level 2's
// once left out its segmenter's, so new weights of a learned segmenter would have reused a
// stale cache).
TEST(LevelKeys, ChangeWithTheFilesOfEveryChosenBackend) {
  static const bool registered = [] {
    AddBackend<StampedSegmenterOptions>(
        &PrimitiveSegmenters(), "stamped_for_test", "reads a file",
        std::function<std::unique_ptr<PrimitiveSegmenter>(const StampedSegmenterOptions&)>(
            [](const StampedSegmenterOptions&) -> std::unique_ptr<PrimitiveSegmenter> { return nullptr; }),
        std::function<std::string(const StampedSegmenterOptions&)>([](const StampedSegmenterOptions& options) {
          std::ifstream file(options.file);
          return std::string(std::istreambuf_iterator<char>(file), {});
        }));
    return true;
  }();
  ASSERT_TRUE(registered);
  const testing::ScopedTempDir dir;
  const std::filesystem::path weights = dir.path() / "weights.txt";
  std::ofstream(weights) << "first";
  PipelineOptions options;
  options.shapes.segmentation.SetBackend("stamped_for_test");
  options.shapes.segmentation.SetOptions("stamped_for_test", {{"file", weights.string()}});
  const Capture capture;
  const std::vector<ObjectModel> models;
  const std::vector<cv::Mat> images;
  const SharedSift sift(images, SiftRequest());
  const ProgressCallback progress;
  const RunInputs inputs{capture, models, images, sift, options, dir.path(), progress};
  const std::string level1 = Level1Stage().Key(inputs), level2 = Level2Stage().Key(inputs);
  std::ofstream(weights) << "second";
  EXPECT_NE(Level2Stage().Key(inputs), level2);
  EXPECT_EQ(Level1Stage().Key(inputs), level1);  // reads no segmenter
  options.debug = true;
  EXPECT_NE(Level2Stage().Key(inputs), Level2Stage().Key(RunInputs{capture, models, images, sift, PipelineOptions(),
                                                                   dir.path(), progress}));
}

}  // namespace
}  // namespace mvf
