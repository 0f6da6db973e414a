#include "mvf/io/capture.h"

#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

using ::testing::HasSubstr;

// A valid two-frame capture with 64x48 images and one PLY mesh, as JSON to mutate per test.
class CaptureReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
    std::filesystem::create_directories(dir_.path() / "images");
    for (int i = 0; i < 2; ++i) {
      cv::imwrite((dir_.path() / ("images/" + std::to_string(i) + ".png")).string(), image);
    }
    std::filesystem::create_directories(dir_.path() / "models");
    WriteFileAtomically(dir_.path() / "models/box.ply",
                        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    Capture capture;
    capture.folder = dir_.path();
    capture.camera.width = 64;
    capture.camera.height = 48;
    capture.camera.fx = capture.camera.fy = 60;
    capture.camera.cx = 31.5;
    capture.camera.cy = 23.5;
    for (int i = 0; i < 2; ++i) {
      CaptureFrame frame;
      frame.image = "images/" + std::to_string(i) + ".png";
      frame.world_from_camera.translation = Eigen::Vector3d(0.1 * i, 0, 0.5);
      frame.camera = capture.camera;
      if (i == 1) frame.stamp_s = 1734264000.125;
      capture.frames.push_back(frame);
    }
    capture.objects.push_back({"Box", "models/box.ply", 0.01, Symmetry::kCylindrical, std::nullopt});
    WriteCapture(capture);
    json_ = ReadJsonFile(dir_.path() / "scene.json");
  }

  // Writes the mutated JSON and returns the reader's error message ("" if it accepted it).
  std::string ReadError() {
    WriteJsonAtomically(dir_.path() / "scene.json", json_);
    try {
      ReadCapture(dir_.path());
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "";
  }

  testing::ScopedTempDir dir_;
  nlohmann::json json_;
};

TEST_F(CaptureReaderTest, AcceptsValidCaptureAndRoundTrips) {
  const Capture capture = ReadCapture(dir_.path());
  ASSERT_EQ(capture.frames.size(), 2u);
  EXPECT_EQ(capture.frames[1].image, "images/1.png");
  EXPECT_NEAR(capture.frames[1].world_from_camera.translation.x(), 0.1, 1e-15);
  EXPECT_EQ(capture.camera.cx, 31.5);
  ASSERT_EQ(capture.objects.size(), 1u);
  EXPECT_EQ(capture.objects[0].symmetry, Symmetry::kCylindrical);
  EXPECT_EQ(capture.objects[0].mesh_scale, 0.01);
  EXPECT_FALSE(capture.frames[0].stamp_s.has_value());
  ASSERT_TRUE(capture.frames[1].stamp_s.has_value());
  EXPECT_EQ(*capture.frames[1].stamp_s, 1734264000.125);
}

TEST_F(CaptureReaderTest, RejectsANonNumericStamp) {
  json_["frames"][0]["stamp_s"] = "noon";
  EXPECT_NE(ReadError().find("frames[0].stamp_s"), std::string::npos);
}

TEST_F(CaptureReaderTest, RejectsMissingSceneJson) {
  std::filesystem::remove(dir_.path() / "scene.json");
  EXPECT_THROW(ReadCapture(dir_.path()), std::runtime_error);
  try {
    ReadCapture(dir_.path());
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("scene.json: file not found"));
  }
}

TEST_F(CaptureReaderTest, RejectsInvalidJson) {
  WriteFileAtomically(dir_.path() / "scene.json", "{\"format\": ");
  try {
    ReadCapture(dir_.path());
    FAIL();
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("invalid JSON"));
  }
}

TEST_F(CaptureReaderTest, RejectsWrongFormatTag) {
  json_["format"] = "mvfusion-capture/9";
  EXPECT_THAT(ReadError(), HasSubstr("format: expected \"mvfusion-capture/1\""));
}

TEST_F(CaptureReaderTest, RejectsMissingKey) {
  json_["camera"].erase("fx");
  EXPECT_THAT(ReadError(), HasSubstr("scene.json: camera.fx: missing"));
}

TEST_F(CaptureReaderTest, RejectsWrongMatrixShape) {
  json_["frames"][1]["world_from_camera"].erase(3);
  EXPECT_THAT(ReadError(), HasSubstr("frames[1].world_from_camera: expected 4 rows of 4 numbers"));
}

TEST_F(CaptureReaderTest, RejectsNonRigidRotation) {
  json_["frames"][0]["world_from_camera"][0][0] = 1.2;
  EXPECT_THAT(ReadError(), HasSubstr("frames[0].world_from_camera: not a rigid transform: rotation "
                                     "is not orthonormal"));
}

TEST_F(CaptureReaderTest, RejectsNonNumericPoseEntry) {
  json_["frames"][0]["world_from_camera"][1][3] = nullptr;  // NaN is written as null in JSON
  EXPECT_THAT(ReadError(), HasSubstr("frames[0].world_from_camera[1][3]: expected a number"));
}

TEST_F(CaptureReaderTest, RejectsMissingImage) {
  std::filesystem::remove(dir_.path() / "images/1.png");
  EXPECT_THAT(ReadError(), HasSubstr("frames[1].image: image not found"));
}

TEST_F(CaptureReaderTest, RejectsCorruptImage) {
  WriteFileAtomically(dir_.path() / "images/0.png", "\x89PNG\r\n\x1a\n garbage");
  EXPECT_THAT(ReadError(), HasSubstr("frames[0].image: cannot decode image"));
}

TEST_F(CaptureReaderTest, RejectsImageSizeMismatch) {
  cv::imwrite((dir_.path() / "images/1.png").string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(0)));
  EXPECT_THAT(ReadError(), HasSubstr("is 32x24 but its camera is 64x48"));
}

TEST_F(CaptureReaderTest, RejectsMissingMesh) {
  json_["objects"][0]["mesh"] = "models/nothing.obj";
  EXPECT_THAT(ReadError(), HasSubstr("objects[0].mesh: mesh file not found"));
}

TEST_F(CaptureReaderTest, RejectsUnknownSymmetry) {
  json_["objects"][0]["symmetry"] = "spherical";
  EXPECT_THAT(ReadError(), HasSubstr("objects[0].symmetry: expected \"none\" or \"cylindrical\""));
}

TEST_F(CaptureReaderTest, RejectsEmptyFrameList) {
  json_["frames"] = nlohmann::json::array();
  EXPECT_THAT(ReadError(), HasSubstr("frames: no frames"));
}

TEST_F(CaptureReaderTest, RejectsAbsoluteImagePath) {
  json_["frames"][0]["image"] = "/etc/passwd";
  EXPECT_THAT(ReadError(), HasSubstr("must be relative to the capture folder"));
}

TEST_F(CaptureReaderTest, RejectsPathsThatLeaveTheCaptureFolder) {
  json_["frames"][0]["image"] = "../../../etc/passwd";
  EXPECT_THAT(ReadError(), HasSubstr("frames[0].image: must stay inside the capture folder, got ../../../etc/passwd"));
  json_["frames"][0]["image"] = "images/../images/0.png";  // inside after all
  json_["objects"][0]["mesh"] = "models/../../box.ply";
  EXPECT_THAT(ReadError(), HasSubstr("objects[0].mesh: must stay inside the capture folder"));
}

// A PNG whose header states 20000x20000 pixels (the rest is no image): refused by its header's
// size, not decoded, and ReadImageHeaderSize reads PNG and JPEG headers as OpenCV writes them.
TEST_F(CaptureReaderTest, RefusesAWrongImageSizeFromItsHeaderBeforeDecoding) {
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x4e\x20\0\0\x4e\x20\x08\x02\0\0\0", 29);
  WriteFileAtomically(dir_.path() / "images/1.png", png + std::string(64, 'x'));
  EXPECT_THAT(ReadError(), HasSubstr("frames[1].image: " + (dir_.path() / "images/1.png").string() +
                                     " is 20000x20000 but its camera is 64x48"));
  const std::filesystem::path jpeg = dir_.path() / "images/small.jpg";
  cv::imwrite(jpeg.string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(0, 128, 255)));
  EXPECT_EQ(ReadImageHeaderSize(jpeg), cv::Size(32, 24));
  EXPECT_EQ(ReadImageHeaderSize(dir_.path() / "images/0.png"), cv::Size(64, 48));
  EXPECT_EQ(ReadImageHeaderSize(dir_.path() / "models/box.ply"), std::nullopt);
}

// camera.mask: an image of the camera's size inside the folder, white = scene, read as 0 / 255.
TEST_F(CaptureReaderTest, ReadsTheCameraMaskAndRejectsOneOfAnotherSize) {
  cv::Mat mask(48, 64, CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 40, 20, 8)).setTo(30);
  mask.at<std::uint8_t>(0, 0) = 200;
  cv::imwrite((dir_.path() / "mask.png").string(), mask);
  json_["camera"]["mask"] = "mask.png";
  EXPECT_EQ(ReadError(), "");
  const Capture capture = ReadCapture(dir_.path());
  EXPECT_EQ(capture.camera_mask, "mask.png");
  const cv::Mat read = ReadCameraMask(capture);
  EXPECT_EQ(read.at<std::uint8_t>(44, 10), 0);
  EXPECT_EQ(read.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(cv::countNonZero(read), 48 * 64 - 160);
  WriteCapture(capture);  // written back as it was read
  EXPECT_EQ(ReadJsonFile(dir_.path() / "scene.json")["camera"]["mask"], "mask.png");
  cv::imwrite((dir_.path() / "mask.png").string(), cv::Mat(24, 32, CV_8U, cv::Scalar(255)));
  EXPECT_THAT(ReadError(), HasSubstr("camera.mask: " + (dir_.path() / "mask.png").string() +
                                     " is 32x24 but the camera is 64x48"));
  // The pipeline reads the JSON alone and then every image: that refuses the mask as early.
  EXPECT_THAT([&] { ReadCaptureImages(ReadCapture(dir_.path(), {.check_images = false})); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("camera.mask: ")));
  json_["camera"]["mask"] = "../mask.png";
  EXPECT_THAT(ReadError(), HasSubstr("camera.mask: must stay inside the capture folder"));
}

TEST_F(CaptureReaderTest, ReadsGravityAsAUnitDirectionAndRejectsAZeroOne) {
  json_["gravity"] = {0, 0, -9.81};
  EXPECT_EQ(ReadError(), "");
  const Capture capture = ReadCapture(dir_.path());
  ASSERT_TRUE(capture.gravity);
  EXPECT_EQ(*capture.gravity, Eigen::Vector3d(0, 0, -1));
  WriteCapture(capture);
  EXPECT_EQ(*ReadCapture(dir_.path()).gravity, Eigen::Vector3d(0, 0, -1));
  json_["gravity"] = {0, 0, 0};
  EXPECT_THAT(ReadError(), HasSubstr("gravity: must be a direction, not zero"));
  json_["gravity"] = {0, -1};
  EXPECT_THAT(ReadError(), HasSubstr("gravity"));
}

TEST_F(CaptureReaderTest, RejectsDuplicateObjectNames) {
  json_["objects"].push_back(json_["objects"][0]);
  EXPECT_THAT(ReadError(), HasSubstr("objects[1].name: duplicate object name \"Box\""));
}

TEST_F(CaptureReaderTest, RejectsBadDistortionLength) {
  json_["camera"]["distortion"] = {0.1, 0.2};
  EXPECT_THAT(ReadError(), HasSubstr("camera.distortion: expected [k1, k2, p1, p2, k3]"));
}

TEST_F(CaptureReaderTest, RejectsNonPositiveFocalLength) {
  json_["frames"][1]["camera"] = json_["camera"];
  json_["frames"][1]["camera"]["fy"] = 0;
  EXPECT_THAT(ReadError(), HasSubstr("frames[1].camera: fx and fy must be positive"));
}

TEST_F(CaptureReaderTest, PerFrameCameraOverridesSharedOne) {
  json_["frames"][1]["camera"] = json_["camera"];
  json_["frames"][1]["camera"]["fx"] = 61.0;
  EXPECT_EQ(ReadError(), "");
  const Capture capture = ReadCapture(dir_.path());
  EXPECT_EQ(capture.frames[0].camera.fx, 60.0);
  EXPECT_EQ(capture.frames[1].camera.fx, 61.0);
  EXPECT_TRUE(capture.frames[1].has_own_camera);
}

}  // namespace
}  // namespace mvf
