#include "mvf/synth/synthesize.h"

#include <algorithm>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/eval/depth_errors.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/mesh_io.h"
#include "mvf/render/render_scene.h"
#include "mvf/render/renderer.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

SynthOptions SmallScene() {
  SynthOptions options;
  options.num_frames = 4;
  options.width = 200;
  options.height = 150;
  options.layout.num_primitives = 5;
  options.supersampling = 1;
  options.surface_spacing = 0.005;
  return options;
}

TEST(Synthesize, GroundTruthMatchesRenderedDepthWithinOneMillimetre) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallScene();
  options.seed = testing::TestSeed();
  const SynthResult result = Synthesize(options, dir.path() / "capture", false);
  EXPECT_EQ(result.num_frames, 4);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  ASSERT_EQ(truth.primitives.size(), static_cast<std::size_t>(result.num_primitives));
  ASSERT_EQ(capture.objects.size(), 2u);
  std::vector<Primitive> shapes;
  std::vector<int> ids;
  for (const GroundTruthPrimitive& primitive : truth.primitives) {
    shapes.push_back(primitive.shape);
    ids.push_back(primitive.instance_id);
  }
  std::size_t checked = 0;
  double max_error = 0;
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const std::string name = capture.frames[i].image.substr(std::string("images/").size());
    const cv::Mat depth = cv::imread((dir.path() / "capture/truth/depth" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat instance = cv::imread((dir.path() / "capture/truth/instance" / name).string(), cv::IMREAD_UNCHANGED);
    const PrimitiveDepthErrors errors =
        DepthErrorsAgainstPrimitives(depth, instance, capture.camera, truth.world_from_camera[i], shapes, ids, 2);
    EXPECT_EQ(errors.misses, 0) << "pixels labelled with a primitive that their ray misses";
    checked += errors.errors_m.size();
    for (double e : errors.errors_m) max_error = std::max(max_error, e);
  }
  EXPECT_GT(checked, 200u);
  EXPECT_LT(max_error, 0.001);
}

// A real shape's true surface (groundtruth.json's primitives[k].mesh) is what was rendered: alone,
// it gives the true depth of its instance's pixels.
TEST(Synthesize, RealShapesWriteTheSurfaceTheyWereRenderedFrom) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallScene();
  options.seed = testing::TestSeed();
  options.layout.real_shape_fraction = 1;
  Synthesize(options, dir.path() / "capture", false);
  const std::filesystem::path folder = dir.path() / "capture";
  const Capture capture = ReadCapture(folder);
  const GroundTruth truth = ReadGroundTruth(folder / "groundtruth.json", capture.frames.size());
  int meshes = 0;
  std::size_t checked = 0;
  for (const GroundTruthPrimitive& primitive : truth.primitives) {
    ASSERT_NE(primitive.kind, "primitive");
    if (primitive.kind == "leaning_box") {
      EXPECT_EQ(primitive.mesh, "");  // its primitive is exact
      continue;
    }
    ++meshes;
    RenderScene scene;
    scene.AddMesh(ReadMesh(folder / primitive.mesh), {static_cast<std::uint16_t>(primitive.instance_id), 1, false});
    scene.Commit();
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      const std::string name = capture.frames[i].image.substr(std::string("images/").size());
      const cv::Mat depth = cv::imread((folder / "truth/depth" / name).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat instance = cv::imread((folder / "truth/instance" / name).string(), cv::IMREAD_UNCHANGED);
      const RenderedView alone = RenderView(scene, capture.camera, truth.world_from_camera[i], {.shadows = false});
      for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
          if (instance.at<std::uint16_t>(y, x) != primitive.instance_id || depth.at<std::uint16_t>(y, x) == 0) continue;
          ++checked;
          ASSERT_NEAR(alone.depth.at<float>(y, x), 0.001 * depth.at<std::uint16_t>(y, x), 0.0011) << primitive.mesh << " frame " << i;
        }
      }
    }
  }
  EXPECT_GT(meshes, 0);
  EXPECT_GT(checked, 200u);
}

// The gripper sits at the same pixels in every frame, with no true depth or instance there and
// truth/rig_mask.png marking it; the backdrop replaces the room in the middle run of frames only;
// the clock changes from frame to frame.
TEST(Synthesize, TheRigInViewIsRigidToTheCamera) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallScene();
  options.num_frames = 6;
  options.rig.gripper = true;
  options.rig.backdrop_share = 0.34;
  options.rig.timestamp = true;
  options.sensor.noise_sigma = 0;
  Synthesize(options, dir.path() / "capture", false);
  const std::filesystem::path folder = dir.path() / "capture";
  const cv::Mat rig = cv::imread((folder / "truth/rig_mask.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(rig.size(), cv::Size(200, 150));
  const double share = cv::countNonZero(rig) / 30000.0;
  EXPECT_GT(share, 0.05);
  EXPECT_LT(share, 0.15);
  EXPECT_EQ(rig.at<std::uint8_t>(145, 30), 255);  // a finger's foot, lower left
  EXPECT_EQ(rig.at<std::uint8_t>(75, 100), 0);
  std::vector<cv::Mat> images;
  for (int f = 0; f < 6; ++f) {
    images.push_back(cv::imread((folder / "images" / (std::string("00000") + std::to_string(f) + ".png")).string()));
    const cv::Mat depth = cv::imread((folder / "truth/depth" / (std::string("00000") + std::to_string(f) + ".png")).string(),
                                     cv::IMREAD_UNCHANGED);
    cv::Mat depth_on_rig = cv::Mat::zeros(depth.size(), depth.type());
    depth.copyTo(depth_on_rig, rig);
    EXPECT_EQ(cv::countNonZero(depth_on_rig), 0) << "frame " << f;
  }
  cv::Mat difference;
  cv::absdiff(images[0], images[5], difference);
  cv::Mat grey;
  cv::cvtColor(difference, grey, cv::COLOR_BGR2GRAY);
  EXPECT_LE(cv::mean(grey, rig)[0], 1.0);  // the fingers do not move (no sensor noise here)
  EXPECT_GT(cv::mean(grey, rig == 0)[0], 5.0);  // the scene does
  const cv::Rect clock(0, 0, 70, 8);
  EXPECT_GT(cv::norm(images[1](clock), images[2](clock), cv::NORM_L1), 0);
}

TEST(Synthesize, PairsAndNearSizeDecoy) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallTestCaptureOptions(1, 1);
  options.seed = testing::TestSeed();
  options.num_known_cans = 0;
  options.num_known_plain_boxes = 1;
  options.num_known_pairs = 1;  // the grocery box twice
  options.near_size_decoy = true;
  Synthesize(options, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  std::vector<std::string> listed, placed;
  for (const KnownObject& object : capture.objects) listed.push_back(object.name);
  for (const GroundTruthObject& object : truth.objects) placed.push_back(object.name);
  EXPECT_EQ(listed, (std::vector<std::string>{"GroceryBox0", "PlainBox0", "PlainBox0Large"}));
  EXPECT_EQ(placed, (std::vector<std::string>{"GroceryBox0", "GroceryBox0", "PlainBox0"}));
  const Eigen::Vector3d box = ReadMesh(dir.path() / "capture" / capture.objects[1].mesh).BoundingBox().sizes();
  const Eigen::Vector3d decoy = ReadMesh(dir.path() / "capture" / capture.objects[2].mesh).BoundingBox().sizes();
  const Eigen::Vector3d ratio = decoy.cwiseQuotient(box);
  std::vector<double> sorted(ratio.data(), ratio.data() + 3);
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NEAR(sorted[0], 1.0, 1e-5);
  EXPECT_NEAR(sorted[1], 1.0, 1e-5);
  EXPECT_GE(sorted[2], 1.1 - 1e-5);
  EXPECT_LE(sorted[2], 1.15 + 1e-5);
  const Eigen::Vector3d offset = truth.objects[1].world_from_object.translation - truth.objects[0].world_from_object.translation;
  EXPECT_LT(offset.head<2>().norm(), 0.3);  // side by side
}

TEST(Synthesize, SameSeedGivesIdenticalCaptures) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallScene();
  options.num_frames = 2;
  Synthesize(options, dir.path() / "a", false);
  Synthesize(options, dir.path() / "b", false);
  for (const char* file : {"scene.json", "groundtruth.json", "images/000001.png", "truth/keypoints.json"}) {
    EXPECT_EQ(ReadFileToString(dir.path() / "a" / file), ReadFileToString(dir.path() / "b" / file)) << file;
  }
  options.seed = 2;
  Synthesize(options, dir.path() / "c", false);
  EXPECT_NE(ReadFileToString(dir.path() / "a/scene.json"), ReadFileToString(dir.path() / "c/scene.json"));
}

TEST(Synthesize, KinematicPosesCarryTheRequestedNoise) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallScene();
  options.num_frames = 40;
  options.width = options.height = 64;
  options.layout.num_primitives = 0;
  options.num_known_boxes = options.num_known_cans = 0;
  options.noise.rotation_sigma_deg = 0;
  options.noise.translation_sigma_m = 0;
  options.noise.hand_eye_rotation_deg = 0.5;
  options.noise.hand_eye_translation_m = 0.005;
  Synthesize(options, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json");
  ASSERT_TRUE(truth.true_camera_from_kinematic_camera);
  // Without per-frame noise every frame is off by exactly the hand-eye error.
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const Rigid3d error = truth.world_from_camera[i].Inverse() * capture.frames[i].world_from_camera;
    EXPECT_THAT(error.ToMatrix(), testing::MatrixNear(truth.true_camera_from_kinematic_camera->ToMatrix(), 1e-9));
  }
  EXPECT_NEAR(RotationDistanceDeg(*truth.true_camera_from_kinematic_camera, Rigid3d()), 0.5, 1e-9);
  EXPECT_NEAR(truth.true_camera_from_kinematic_camera->translation.norm(), 0.005, 1e-12);
}

TEST(Synthesize, RefusesToReplaceExistingFolderWithoutOverwrite) {
  testing::ScopedTempDir dir;
  std::filesystem::create_directories(dir.path() / "capture");
  WriteFileAtomically(dir.path() / "capture/keep.txt", "precious");
  SynthOptions options = SmallScene();
  options.num_frames = 1;
  EXPECT_THROW(Synthesize(options, dir.path() / "capture", false), std::runtime_error);
  EXPECT_EQ(ReadFileToString(dir.path() / "capture/keep.txt"), "precious");
  Synthesize(options, dir.path() / "capture", true);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "capture/keep.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "capture/scene.json"));
}

TEST(SynthOptions, JsonRoundTripAndUnknownKeys) {
  SynthOptions options;
  options.num_frames = 17;
  options.layout.clutter = Clutter::kTouching;
  options.models.push_back({"mesh.obj", 0.01, "Ketchup", "none"});
  const SynthOptions read = SynthOptionsFromJson(SynthOptionsToJson(options), "test");
  EXPECT_EQ(read.num_frames, 17);
  EXPECT_EQ(read.layout.clutter, Clutter::kTouching);
  ASSERT_EQ(read.models.size(), 1u);
  EXPECT_EQ(read.models[0].scale, 0.01);
  EXPECT_THAT([] { SynthOptionsFromJson({{"layout", {{"clutterr", "sparse"}}}}, "config.json"); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  ::testing::HasSubstr("config.json: unknown option 'layout.clutterr'")));
}

}  // namespace
}  // namespace mvf
