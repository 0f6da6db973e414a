#include "mvf/scene/pipeline.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/eval/primitive_metrics.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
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

TEST_F(PipelineTest, WithoutLevelsOneAndTwoWritesKinematicPosesAndColmapExport) {
  PipelineOptions options;
  options.levels = {3};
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

TEST_F(PipelineTest, LevelTwoAloneNeedsLevelOneOutputs) {
  PipelineOptions options;
  options.levels = {2};
  EXPECT_THAT([&] { RunPipeline(capture(), out(), options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("run with --levels 1 first")));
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

TEST(Pipeline, LevelOneThenLevelTwoWriteTheirOutputs) {
  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.num_frames = 10;
  synth.supersampling = 1;
  synth.surface_spacing = 0.01;
  Synthesize(synth, dir.path() / "capture", false);
  PipelineOptions options;
  options.levels = {1};
  const PipelineResult result = RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  const SceneModel model = ReadSceneModel(dir.path() / "out/scene_model.json", 10);
  EXPECT_EQ(model.levels, std::vector<int>{1});
  EXPECT_EQ(model.stages, (std::vector<std::string>{"pose_refinement", "stereo", "fusion"}));
  for (const char* stage : {"pose_refinement", "stereo", "fusion"}) EXPECT_GT(model.timings_s.at(stage), 0);
  ASSERT_TRUE(model.kinematic_camera_from_camera);
  const PointCloud cloud = ReadPointCloudPly(dir.path() / "out" / model.point_cloud);
  EXPECT_GT(cloud.size(), 10000u);
  EXPECT_TRUE(cloud.HasColors() && cloud.HasNormals());
  int depth_maps = 0;
  double depth_pixels = 0;
  for (const SceneFrame& frame : model.frames) {
    EXPECT_TRUE(frame.depth_range);
    if (frame.depth_map.empty()) continue;
    ++depth_maps;
    const cv::Mat depth = ReadDepthImage(dir.path() / "out" / frame.depth_map);
    EXPECT_EQ(depth.cols, synth.width);
    depth_pixels += static_cast<double>(cv::countNonZero(depth)) / depth.total();
  }
  EXPECT_EQ(depth_maps, static_cast<int>(result.dense->reference_frames.size()));
  EXPECT_GE(depth_maps, 5);
  // Ten frames spread over the whole path: 20 degrees between neighbours, so the depth maps at
  // the ends of the path keep few confirmed pixels.
  EXPECT_GT(depth_pixels / depth_maps, 0.1);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out/sparse_points.ply"));
  EXPECT_EQ(ReadColmapText(dir.path() / "out/colmap").images.size(), 10u);

  // Level 2 on its own reuses Level 1's outputs in the folder.
  options.levels = {2};
  RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  const SceneModel both = ReadSceneModel(dir.path() / "out/scene_model.json", 10);
  EXPECT_EQ(both.levels, (std::vector<int>{1, 2}));
  EXPECT_EQ(both.stages, (std::vector<std::string>{"pose_refinement", "stereo", "fusion", "depth_refinement",
                                                   "segmentation", "voting", "fitting"}));
  ASSERT_TRUE(both.table_plane);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out/primitives.ply"));
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", 10);
  std::vector<Primitive> true_shapes, predicted;
  for (const GroundTruthPrimitive& p : truth.primitives) true_shapes.push_back(p.shape);
  for (const ScenePrimitive& p : both.primitives) {
    predicted.push_back(p.shape);
    EXPECT_GT(ReadPointCloudPly(dir.path() / "out" / p.points).size(), 50u);
  }
  const PrimitiveMetrics metrics = EvaluatePrimitives(true_shapes, predicted, {},
                                                      KnownObjectSolids(ReadCapture(dir.path() / "capture"), truth),
                                                      both.table_plane);
  EXPECT_GE(metrics.detection_rate, 0.75) << metrics.num_detected << " of " << metrics.num_truth;
  EXPECT_LE(metrics.num_false_positives, 1);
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
