#include "mvf/io/colmap_text.h"

#include <cstdlib>

#include <gtest/gtest.h>

#include "mvf/io/atomic_file.h"
#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

using ::testing::HasSubstr;

std::vector<CaptureFrame> RandomFrames(Rng& rng) {
  Camera shared;
  shared.width = 640;
  shared.height = 480;
  shared.fx = 610.25;
  shared.fy = 611.5;
  shared.cx = 319.75;
  shared.cy = 241.125;
  Camera distorted = shared;
  distorted.distortion = {0.05, -0.01, 0.001, 0.0005, 0.0};
  std::vector<CaptureFrame> frames;
  for (int i = 0; i < 6; ++i) {
    CaptureFrame frame;
    frame.image = "images/" + std::to_string(100 + i) + ".png";
    frame.world_from_camera =
        Rigid3d::FromRotationVector(rng.NormalVector3(1.0), rng.NormalVector3(0.5));
    frame.camera = i == 4 ? distorted : shared;
    frame.has_own_camera = i == 4;
    frames.push_back(frame);
  }
  return frames;
}

TEST(ColmapText, RoundTripKeepsPosesAndIntrinsics) {
  Rng rng(testing::TestSeed());
  const std::vector<CaptureFrame> frames = RandomFrames(rng);
  testing::ScopedTempDir dir;
  WriteColmapText(ColmapModelFromFrames(frames), dir.path());
  const ColmapModel model = ReadColmapText(dir.path());
  EXPECT_EQ(model.cameras.size(), 2u);
  const Capture capture = CaptureFromColmap(model, dir.path() / "capture", "");
  ASSERT_EQ(capture.frames.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(capture.frames[i].image, frames[i].image);
    EXPECT_THAT(capture.frames[i].world_from_camera, testing::Rigid3dNear(frames[i].world_from_camera, 1e-9, 1e-12));
    const Camera& a = capture.frames[i].camera;
    const Camera& b = frames[i].camera;
    EXPECT_NEAR(a.cx, b.cx, 1e-12);
    EXPECT_NEAR(a.cy, b.cy, 1e-12);
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_EQ(capture.frames[i].has_own_camera, frames[i].has_own_camera);
  }
}

// A five-coefficient calibration (ROS's plumb_bob) has k3: FULL_OPENCV with k4..k6 zero holds it.
// The other side is COLMAP 3.8 itself: its model_converter reads our text model, writes it as
// binary and back as text, and we read that.
TEST(ColmapText, K3CameraRoundTripsThroughColmapAsFullOpencv) {
  Camera camera = Camera::Pinhole(640, 480, 600);
  camera.distortion = {-0.28, 0.07, 0.0004, -0.0002, 0.012};
  const std::vector<CaptureFrame> frames = {{"a.png", Rigid3d(), camera, false, std::nullopt},
                                            {"b.png", Rigid3d::FromRotationVector({0, 0.1, 0}, {0.1, 0, 0}), camera, false, std::nullopt}};
  testing::ScopedTempDir dir;
  WriteColmapText(ColmapModelFromFrames(frames), dir.path() / "ours");
  EXPECT_THAT(ReadFileToString(dir.path() / "ours" / "cameras.txt"), HasSubstr("1 FULL_OPENCV 640 480 600 600 320 240 -0.28"));
  EXPECT_EQ(ReadColmapText(dir.path() / "ours").cameras.at(1), camera);
  if (std::system("command -v colmap > /dev/null") != 0) GTEST_SKIP() << "colmap is not installed (scripts/setup installs it)";
  for (const char* format : {"BIN", "TXT"}) {
    const std::filesystem::path from = dir.path() / (std::string(format) == "BIN" ? "ours" : "bin");
    const std::filesystem::path to = dir.path() / (std::string(format) == "BIN" ? "bin" : "back");
    std::filesystem::create_directories(to);
    const std::string command = "colmap model_converter --input_path " + from.string() + " --output_path " +
                                to.string() + " --output_type " + format + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  const Camera back = ReadColmapText(dir.path() / "back").cameras.at(1);
  EXPECT_EQ(back.distortion, camera.distortion);
  EXPECT_EQ(back.fx, camera.fx);
  EXPECT_NEAR(back.cx, camera.cx, 1e-12);
}

TEST(ColmapText, RejectsFullOpencvWithRationalCoefficients) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "cameras.txt", "1 FULL_OPENCV 640 480 600 600 320 240 0.1 0 0 0 0 0.2 0 0\n");
  WriteFileAtomically(dir.path() / "images.txt", "1 1 0 0 0 0 0 0 1 a.png\n\n");
  EXPECT_THAT([&] { ReadColmapText(dir.path()); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("cameras.txt: line 1: FULL_OPENCV with rational")));
}

TEST(ColmapText, ShiftsPrincipalPointByHalfPixel) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "cameras.txt", "1 PINHOLE 640 480 600 600 320 240\n");
  WriteFileAtomically(dir.path() / "images.txt",
                      "# comment\n1 1 0 0 0 0.1 0.2 0.3 1 a.png\n\n");
  const ColmapModel model = ReadColmapText(dir.path());
  EXPECT_EQ(model.cameras.at(1).cx, 319.5);
  EXPECT_EQ(model.cameras.at(1).cy, 239.5);
  ASSERT_EQ(model.images.size(), 1u);
  EXPECT_EQ(model.images[0].name, "a.png");
  EXPECT_EQ(model.images[0].camera_from_world.translation, Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(ColmapText, RejectsUnknownCameraModelWithLineNumber) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "cameras.txt", "# c\n1 FISHEYE 640 480 600 320 240\n");
  WriteFileAtomically(dir.path() / "images.txt", "1 1 0 0 0 0 0 0 1 a.png\n\n");
  try {
    ReadColmapText(dir.path());
    FAIL();
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("cameras.txt: line 2: unsupported camera model FISHEYE"));
  }
}

TEST(ColmapText, RejectsImageWithUnknownCamera) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "cameras.txt", "1 PINHOLE 640 480 600 600 320 240\n");
  WriteFileAtomically(dir.path() / "images.txt", "1 1 0 0 0 0 0 0 7 a.png\n\n");
  EXPECT_THROW(ReadColmapText(dir.path()), std::runtime_error);
}

TEST(ColmapText, ReadsPointTracksOncePerImage) {
  testing::ScopedTempDir dir;
  WriteFileAtomically(dir.path() / "cameras.txt", "1 PINHOLE 640 480 600 600 320 240\n");
  WriteFileAtomically(dir.path() / "images.txt", "1 1 0 0 0 0 0 0 1 a.png\n\n2 1 0 0 0 0.1 0 0 1 b.png\n\n");
  WriteFileAtomically(dir.path() / "points3D.txt",
                      "# POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                      "7 0.1 0.2 1.5 255 0 0 0.4 1 3 2 8 1 9\n");
  const ColmapModel model = ReadColmapText(dir.path());
  ASSERT_EQ(model.points.size(), 1u);
  EXPECT_EQ(model.points[0].position, Eigen::Vector3d(0.1, 0.2, 1.5));
  EXPECT_EQ(model.points[0].image_ids, (std::vector<int>{1, 2}));
  WriteFileAtomically(dir.path() / "points3D.txt", "7 0.1 0.2 1.5 255 0 0 0.4 5 3\n");
  EXPECT_THAT([&] { ReadColmapText(dir.path()); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("points3D.txt: line 1: image id 5")));
}

}  // namespace
}  // namespace mvf
