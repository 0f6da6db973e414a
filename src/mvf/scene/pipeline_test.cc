#include "mvf/scene/pipeline.h"

#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include "mvf/eval/pose_metrics.h"
#include "mvf/eval/primitive_metrics.h"
#include "mvf/grasp/grasps_json.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
#include "mvf/objects/dope_detector.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A generated capture that is quick to make and to run: no anti-aliasing, sparse true surface.
SynthOptions SmallScene(int frames, int width, int height, int primitives) {
  SynthOptions options;
  options.num_frames = frames;
  options.width = width;
  options.height = height;
  options.layout.num_primitives = primitives;
  options.supersampling = 1;
  options.surface_spacing = 0.01;
  return options;
}

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Synthesize(SmallScene(3, 128, 96, 2), capture(), false);
  }
  std::filesystem::path capture() const { return dir_.path() / "capture"; }
  std::filesystem::path out() const { return dir_.path() / "out"; }
  testing::ScopedTempDir dir_;
};

TEST_F(PipelineTest, LevelThreeAloneKeepsKinematicPosesAndWritesColmapExport) {
  PipelineOptions options;
  options.levels = {3};
  const PipelineResult result = RunPipeline(capture(), out(), options);
  EXPECT_EQ(result.num_frames, 3u);
  const SceneModel model = ReadSceneModel(out() / "scene_model.json");
  const Capture input = ReadCapture(capture());
  ASSERT_EQ(model.frames.size(), 3u);
  EXPECT_EQ(model.levels, std::vector<int>{3});
  EXPECT_EQ(model.stages, (std::vector<std::string>{"detection", "pose_fusion", "grasps"}));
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

TEST_F(PipelineTest, DopeDetectorNamesAMissingWeightFile) {
  const Capture input = ReadCapture(capture());
  ASSERT_FALSE(input.objects.empty());
  PipelineOptions options;
  options.levels = {3};
  options.objects.detection.SetBackend("dope");
  options.objects.detection.SetOptions("dope", {{"weights", {{input.objects[0].name, (dir_.path() / "missing.pth").string()}}}});
  EXPECT_THAT([&] { RunPipeline(capture(), out(), options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  DopeAvailable() ? "missing.pth: cannot open the DOPE weight file" : "this build has no libtorch")));
}

// A mistake in Level 3's detector options stops the run before Level 1 has run or written
// anything (it used to surface when Level 3 made its detector).
TEST_F(PipelineTest, ChecksTheDetectorsInputsBeforeAnyLevel) {
  PipelineOptions options;
  options.objects.detection.SetBackend("dope");
  options.objects.detection.SetOptions("dope", {{"weights", {{"NotAnObject", "x.pth"}}}});
  EXPECT_THAT([&] { RunPipeline(capture(), out(), options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  DopeAvailable() ? "'NotAnObject' is not a known object of the capture" : "this build has no libtorch")));
  options.objects.detection.SetBackend("files");
  options.objects.detection.SetOptions("files", {{"folder", (dir_.path() / "no_detections").string()}});
  EXPECT_THAT([&] { RunPipeline(capture(), out(), options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("no such folder of detection files")));
  EXPECT_FALSE(std::filesystem::exists(out() / "stages.json"));
  EXPECT_FALSE(std::filesystem::exists(out() / "point_cloud.ply"));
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
  options.dense.mesh.enabled = true;  // as run --mesh
  const PipelineResult result = RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  const SceneModel model = ReadSceneModel(dir.path() / "out/scene_model.json", 10);
  EXPECT_EQ(model.levels, std::vector<int>{1});
  EXPECT_EQ(model.stages, (std::vector<std::string>{"pose_refinement", "stereo", "fusion", "surface_mesh"}));
  for (const char* stage : {"pose_refinement", "stereo", "fusion", "surface_mesh"}) {
    EXPECT_GT(model.timings_s.at(stage), 0);
  }
  ASSERT_TRUE(model.kinematic_camera_from_camera);
  const PointCloud cloud = ReadPointCloudPly(dir.path() / "out" / model.point_cloud);
  EXPECT_GT(cloud.size(), 10000u);
  EXPECT_TRUE(cloud.HasColors() && cloud.HasNormals());
  ASSERT_EQ(model.surface_mesh, "mesh.ply");
  std::vector<Eigen::Vector3f> mesh_colors;
  const TriangleMesh mesh = ReadMeshPly(dir.path() / "out" / model.surface_mesh, &mesh_colors);
  EXPECT_GT(mesh.triangles.size(), 10000u);
  EXPECT_EQ(mesh_colors.size(), mesh.vertices.size());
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
  EXPECT_EQ(depth_maps, static_cast<int>(result.dense->depth_maps.size()));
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
  EXPECT_EQ(both.stages, (std::vector<std::string>{"pose_refinement", "stereo", "fusion", "surface_mesh",
                                                   "depth_refinement", "segmentation", "voting", "fitting", "grasps"}));
  ASSERT_TRUE(both.table_plane);
  // The grasps of every solid, in grasps.json as the scene model names it.
  EXPECT_EQ(both.grasps, "grasps.json");
  const GraspPlan grasps = ReadGraspPlan(dir.path() / "out/grasps.json");
  ASSERT_EQ(grasps.objects.size(), both.primitives.size());
  for (std::size_t i = 0; i < grasps.objects.size(); ++i) {
    EXPECT_EQ(grasps.objects[i].kind, "primitive");
    EXPECT_EQ(grasps.objects[i].index, static_cast<int>(i));
  }
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out/moveit_grasps.json"));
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
  // Ten frames 20 degrees apart: since Level 1's table hypothesis this scene gives 2 false solids
  // (1 before); the primitive benchmark's 60-frame scenes are the measure (docs/benchmarks.md).
  EXPECT_LE(metrics.num_false_positives, 2);

  // Level 3 on its own: Level 1's refined poses, Level 2 kept; every textured known object found.
  options.levels = {3};
  options.debug = true;
  const PipelineResult third = RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  const SceneModel all = ReadSceneModel(dir.path() / "out/scene_model.json", 10);
  EXPECT_EQ(all.levels, (std::vector<int>{1, 2, 3}));
  // Level 2's solids on the found known objects are gone, the others kept.
  EXPECT_EQ(all.primitives.size() + third.num_primitives_explained, both.primitives.size());
  EXPECT_GE(third.num_primitives_explained, 1);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const std::vector<bool> explained = ExplainedByKnownObjects(all, LoadObjectModels(capture), {});
  EXPECT_EQ(std::count(explained.begin(), explained.end(), true), 0);
  Rng rng(1);
  const std::vector<PoseEvalModel> eval_models = MakePoseEvalModels(LoadObjectModels(capture), 0.005, rng);
  std::vector<PoseInstance> true_poses, fused;
  for (const GroundTruthObject& o : truth.objects) true_poses.push_back({o.name, o.world_from_object});
  for (const SceneObject& o : all.objects) fused.push_back({o.name, o.world_from_object});
  const PoseMetrics poses = EvaluatePoses(true_poses, fused, eval_models);
  EXPECT_EQ(poses.num_false_positives, 0);
  int textured = 0;
  for (const PoseMatch& match : poses.matches) {
    const std::string& name = true_poses[match.truth].name;
    const bool symmetric = std::any_of(eval_models.begin(), eval_models.end(),
                                       [&](const PoseEvalModel& e) { return e.name == name && e.symmetric; });
    if (symmetric) continue;  // banded cans have no features to match
    EXPECT_LT(match.add_m, 0.01) << name;
    ++textured;
  }
  EXPECT_GE(textured, 1);

  // What planners load: every solid and known object in the MoveIt scene, the solids occupied in
  // the OctoMap.
  std::ifstream scene_file(dir.path() / "out/planning_scene.scene");
  std::size_t scene_objects = 0;
  for (std::string line; std::getline(scene_file, line);) scene_objects += line.rfind("* ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(scene_objects, all.primitives.size() + all.objects.size());
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir.path() / "out/occupancy.bt").string()));
  for (const ScenePrimitive& p : all.primitives) {
    const Eigen::Vector3d c = p.shape.world_from_shape.translation;
    const octomap::OcTreeNode* node = tree.search(c.x(), c.y(), c.z());
    EXPECT_TRUE(node != nullptr && tree.isNodeOccupied(node));
  }

  // The detections written by --debug, read back as detection files, give the same poses.
  std::filesystem::copy(dir.path() / "out", dir.path() / "out_files", std::filesystem::copy_options::recursive);
  options.debug = false;
  options.objects.detection.SetBackend("files");
  options.objects.detection.SetOptions("files", {{"folder", (dir.path() / "out_files/debug/detections").string()}});
  RunPipeline(dir.path() / "capture", dir.path() / "out_files", options);
  const SceneModel from_files = ReadSceneModel(dir.path() / "out_files/scene_model.json", 10);
  ASSERT_EQ(from_files.objects.size(), all.objects.size());
  for (std::size_t i = 0; i < all.objects.size(); ++i) {
    EXPECT_EQ(from_files.objects[i].name, all.objects[i].name);
    EXPECT_THAT(from_files.objects[i].world_from_object.ToMatrix(),
                testing::MatrixNear(all.objects[i].world_from_object.ToMatrix(), 1e-6));
  }
}

// stage_cache.h: a rerun loads the levels whose inputs and options did not change.
// A five-coefficient calibration (k3 != 0, as ROS's plumb_bob): the run completes and every
// output that holds the camera reads back with it (COLMAP's FULL_OPENCV). A failure after Level 1
// wrote its files says in its error what OUT holds.
TEST(Pipeline, ACameraWithK3RunsAndAFailureAfterALevelSaysWhatOutHolds) {
  testing::ScopedTempDir dir;
  SynthOptions synth = SmallScene(6, 320, 240, 2);
  synth.distortion = {-0.12, 0.03, 0.0005, -0.0003, 0.02};
  Synthesize(synth, dir.path() / "capture", false);
  const Camera camera = ReadCapture(dir.path() / "capture").camera;
  ASSERT_EQ(camera.distortion, synth.distortion);
  PipelineOptions options;
  options.levels = {1};
  const PipelineResult result = RunPipeline(dir.path() / "capture", dir.path() / "out", options);
  EXPECT_EQ(ReadColmapText(dir.path() / "out/colmap").cameras.at(1), camera);
  const SceneModel model = ReadSceneModel(dir.path() / "out/scene_model.json", 6);
  EXPECT_TRUE(model.HasLevel(1));
  // No mesh unless asked for (run --mesh).
  EXPECT_EQ(model.stages, (std::vector<std::string>{"pose_refinement", "stereo", "fusion"}));
  EXPECT_TRUE(model.surface_mesh.empty());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out/mesh.ply"));

  std::filesystem::create_directories(dir.path() / "blocked");
  WriteFileAtomically(dir.path() / "blocked/colmap", "a file where the run writes a folder");
  EXPECT_THAT([&] { RunPipeline(dir.path() / "capture", dir.path() / "blocked", options); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr(
                  "(OUT is incomplete: this run wrote the files of level 1; OUT/scene_model.json was not written; a rerun "
                  "resumes from the levels recorded in OUT/stages.json)")));
}

TEST(Pipeline, RerunsLoadUnchangedLevelsAndRedoChangedOnes) {
  testing::ScopedTempDir dir;
  Synthesize(SmallScene(6, 320, 240, 3), dir.path() / "capture", false);
  const std::filesystem::path capture = dir.path() / "capture", out = dir.path() / "out";
  PipelineOptions options;
  EXPECT_TRUE(RunPipeline(capture, out, options).cached_levels.empty());
  const SceneModel first = ReadSceneModel(out / "scene_model.json", 6);

  const PipelineResult second = RunPipeline(capture, out, options);
  EXPECT_EQ(second.cached_levels, (std::vector<int>{1, 2, 3}));
  const SceneModel again = ReadSceneModel(out / "scene_model.json", 6);
  EXPECT_EQ(again.levels, first.levels);
  EXPECT_EQ(again.stages, first.stages);
  ASSERT_EQ(again.primitives.size(), first.primitives.size());
  ASSERT_EQ(again.objects.size(), first.objects.size());
  EXPECT_THAT(again.frames[3].world_from_camera.ToMatrix(), testing::MatrixNear(first.frames[3].world_from_camera.ToMatrix(), 1e-9));
  EXPECT_EQ(again.labelled_cloud, first.labelled_cloud);
  // The grasps too: loaded, not planned again.
  EXPECT_TRUE(std::none_of(second.timings.begin(), second.timings.end(),
                           [](const auto& entry) { return entry.first == "grasps"; }));
  EXPECT_EQ(ReadGraspPlan(out / "grasps.json").NumGrasps(), ReadGraspPlan(out / "cache/grasps.json").NumGrasps());
  // A grasp option: only the grasps are planned again.
  options.grasps.max_grasps = 2;
  const PipelineResult fewer = RunPipeline(capture, out, options);
  EXPECT_EQ(fewer.cached_levels, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(std::any_of(fewer.timings.begin(), fewer.timings.end(), [](const auto& entry) { return entry.first == "grasps"; }));
  for (const ObjectGrasps& object : ReadGraspPlan(out / "grasps.json").objects) EXPECT_LE(object.grasps.size(), 2u);

  // A Level 2 option: Level 2 is redone, Levels 1 and 3 are not.
  options.shapes.min_inlier_ratio *= 0.9;
  EXPECT_EQ(RunPipeline(capture, out, options).cached_levels, (std::vector<int>{1, 3}));
  // A run stopped during Level 3 (its record gone): only Level 3 is redone.
  std::filesystem::remove(out / "cache/level3.json");
  EXPECT_EQ(RunPipeline(capture, out, options).cached_levels, (std::vector<int>{1, 2}));
  // A changed image: everything is redone.
  const std::filesystem::path image = capture / "images/000002.png";
  std::filesystem::last_write_time(image, std::filesystem::last_write_time(image) + std::chrono::seconds(5));
  EXPECT_TRUE(RunPipeline(capture, out, options).cached_levels.empty());
}

}  // namespace
}  // namespace mvf
