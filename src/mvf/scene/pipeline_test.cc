#include "mvf/scene/pipeline.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/json_fields.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SynthOptions options;
    options.num_frames = 3;
    options.width = 128;
    options.height = 96;
    options.layout.num_primitives = 2;
    options.supersampling = 1;
    options.surface_spacing = 0.01;
    Synthesize(options, capture(), false);
  }
  std::filesystem::path capture() const { return dir_.path() / "capture"; }
  std::filesystem::path out() const { return dir_.path() / "out"; }
  testing::ScopedTempDir dir_;
};

TEST_F(PipelineTest, WithoutLevelOneWritesKinematicPosesAndColmapExport) {
  PipelineOptions options;
  options.levels = {2, 3};
  const PipelineResult result = RunPipeline(capture(), out(), options);
  EXPECT_EQ(result.num_frames, 3u);
  const SceneModel model = ReadSceneModel(out() / "scene_model.json");
  const Capture input = ReadCapture(capture());
  ASSERT_EQ(model.frames.size(), 3u);
  EXPECT_TRUE(model.levels.empty());
  EXPECT_TRUE(model.stages.empty());
  EXPECT_EQ(model.frames[2].image, input.frames[2].image);
  EXPECT_THAT(model.frames[2].world_from_camera.ToMatrix(),
              testing::MatrixNear(input.frames[2].world_from_camera.ToMatrix(), 1e-12));
  const ColmapModel colmap = ReadColmapText(out() / "colmap");
  ASSERT_EQ(colmap.images.size(), 3u);
  EXPECT_THAT(colmap.images[1].camera_from_world.Inverse().ToMatrix(),
              testing::MatrixNear(input.frames[1].world_from_camera.ToMatrix(), 1e-12));
}

TEST_F(PipelineTest, RejectsSingleFrameCapture) {
  nlohmann::json scene = ReadJsonFile(capture() / "scene.json");
  scene["frames"].erase(1);
  scene["frames"].erase(1);
  WriteJsonAtomically(capture() / "scene.json", scene);
  EXPECT_THAT([&] { RunPipeline(capture(), out(), PipelineOptions()); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("at least 2 frames, got 1")));
  EXPECT_FALSE(std::filesystem::exists(out() / "scene_model.json"));
}

TEST_F(PipelineTest, RejectsBrokenKnownObjectMesh) {
  const Capture input = ReadCapture(capture());
  ASSERT_FALSE(input.objects.empty());
  WriteFileAtomically(input.MeshPath(0), "v 0 0 0\nf 1 2 3\n");
  EXPECT_THROW(RunPipeline(capture(), out(), PipelineOptions()), std::runtime_error);
}

TEST(PipelineOptions, RejectsBadLevelsAndUnknownKeys) {
  PipelineOptions options;
  options.levels = {1, 1};
  EXPECT_FALSE(options.Check(nullptr));
  options.levels = {4};
  EXPECT_FALSE(options.Check(nullptr));
  EXPECT_THROW(PipelineOptionsFromJson({{"level", {1}}}, "config.json"), std::runtime_error);
  EXPECT_EQ(PipelineOptionsFromJson({{"levels", {2}}}, "config.json").levels, std::vector<int>{2});
}

}  // namespace
}  // namespace mvf
