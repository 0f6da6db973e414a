// The text-format importers against files written by an independent writer
// (testdata/write_text_formats.py, pure Python) from a generated capture.
#include "mvf/import/text_captures.h"

#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/json_fields.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

class TextImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScopedTempDir;
    SynthOptions options = SmallTestCaptureOptions(4, 1);
    options.seed = 7;
    Synthesize(options, dir_->path() / "capture", false);
    original_ = new Capture(ReadCapture(dir_->path() / "capture"));
  }
  static void TearDownTestSuite() {
    delete original_;
    delete dir_;
  }
  static fs::path Write(const std::string& format, const std::string& name = "") {
    const fs::path out = dir_->path() / (name.empty() ? format : name);
    const std::string command = "/usr/bin/python3 " + (fs::path(MVF_IMPORT_TESTDATA) / "write_text_formats.py").string() + " " +
                                (dir_->path() / "capture").string() + " " + out.string() + " --format " + format;
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return out;
  }
  static void ExpectSamePoses(const Capture& imported, double tolerance) {
    ASSERT_EQ(imported.frames.size(), original_->frames.size());
    for (std::size_t i = 0; i < imported.frames.size(); ++i) {
      const Rigid3d& a = imported.frames[i].world_from_camera;
      const Rigid3d& b = original_->frames[i].world_from_camera;
      EXPECT_LT((a.translation - b.translation).norm(), tolerance) << "frame " << i;
      EXPECT_LT(a.rotation.angularDistance(b.rotation), tolerance) << "frame " << i;
      EXPECT_EQ(ReadFileToString(imported.ImagePath(i)), ReadFileToString(original_->ImagePath(i))) << "frame " << i;
    }
  }
  static void ExpectCameraNear(const Camera& a, const Camera& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_NEAR(a.fx, b.fx, 1e-9);
    EXPECT_NEAR(a.fy, b.fy, 1e-9);
    EXPECT_NEAR(a.cx, b.cx, 1e-9);
    EXPECT_NEAR(a.cy, b.cy, 1e-9);
  }

  static testing::ScopedTempDir* dir_;
  static Capture* original_;
};

testing::ScopedTempDir* TextImport::dir_ = nullptr;
Capture* TextImport::original_ = nullptr;

TEST_F(TextImport, TransformsJsonUndoesAxesScaleAndAppliedTransform) {
  const fs::path folder = Write("transforms");
  const TextImportSummary summary = ImportTransformsJson(folder / "transforms.json", dir_->path() / "from_transforms");
  EXPECT_EQ(summary.frames, 4u);
  const Capture imported = ReadCapture(dir_->path() / "from_transforms");
  ExpectSamePoses(imported, 1e-9);
  ExpectCameraNear(imported.camera, original_->camera);
  EXPECT_TRUE(imported.frames[1].has_own_camera);  // its own fl_x
  EXPECT_NEAR(imported.frames[1].camera.fx, 1.01 * original_->camera.fx, 1e-9);
  EXPECT_FALSE(imported.frames[0].has_own_camera);
}

TEST_F(TextImport, TransformsJsonWithCameraAngleX) {
  // instant-ngp's form: the horizontal field of view, the size from the images, the principal
  // point at the image centre.
  const fs::path folder = Write("transforms", "transforms_angle");
  nlohmann::json doc = ReadJsonFile(folder / "transforms.json");
  for (const char* key : {"fl_x", "fl_y", "cx", "cy", "w", "h", "camera_model"}) doc.erase(key);
  doc["camera_angle_x"] = 1.0;
  WriteJsonAtomically(folder / "transforms.json", doc);
  ImportTransformsJson(folder / "transforms.json", dir_->path() / "from_angle");
  const Capture imported = ReadCapture(dir_->path() / "from_angle");
  EXPECT_EQ(imported.camera.width, 160);
  EXPECT_NEAR(imported.camera.fx, 80 / std::tan(0.5), 1e-9);
  EXPECT_NEAR(imported.camera.fy, imported.camera.fx, 1e-12);
  EXPECT_NEAR(imported.camera.cx, 79.5, 1e-12);
  EXPECT_NEAR(imported.camera.cy, 59.5, 1e-12);
  ExpectSamePoses(imported, 1e-9);
}

TEST_F(TextImport, TumPairsImagesWithPosesWithinTheLimit) {
  const fs::path folder = Write("tum");
  TumImportOptions options;
  options.camera = original_->camera;
  options.camera.width = options.camera.height = 0;  // from the first image
  const TextImportSummary summary = ImportTumRgbd(folder, options, dir_->path() / "from_tum");
  EXPECT_EQ(summary.frames, 4u);
  EXPECT_EQ(summary.skipped, 1u);  // the image a second after the last pose
  const Capture imported = ReadCapture(dir_->path() / "from_tum");
  ExpectSamePoses(imported, 1e-9);
  ExpectCameraNear(imported.camera, original_->camera);
  ASSERT_TRUE(imported.frames[2].stamp_s.has_value());
  EXPECT_NEAR(*imported.frames[2].stamp_s, 1305031102.375304, 1e-6);
}

TEST_F(TextImport, BopSceneWithModelsAndGroundTruth) {
  const fs::path folder = Write("bop");
  const TextImportSummary summary = ImportBopScene(folder / "test" / "000001", {}, dir_->path() / "from_bop");
  EXPECT_EQ(summary.frames, 4u);
  EXPECT_EQ(summary.objects, 1u);
  EXPECT_EQ(summary.placed_objects, 1u);
  const Capture imported = ReadCapture(dir_->path() / "from_bop");
  ExpectSamePoses(imported, 1e-9);
  ExpectCameraNear(imported.camera, original_->camera);
  ASSERT_EQ(imported.objects.size(), 1u);
  EXPECT_EQ(imported.objects[0].name, "obj_000001");
  EXPECT_EQ(imported.objects[0].mesh_scale, 1e-3);
  EXPECT_EQ(imported.objects[0].symmetry, Symmetry::kCylindrical);
  const GroundTruth truth = ReadGroundTruth(dir_->path() / "from_bop" / "groundtruth.json", 4);
  ASSERT_EQ(truth.objects.size(), 1u);
  const JsonFields fields(folder.string() + "_object.json");
  const Rigid3d expected = fields.Rigid(ReadJsonFile(folder.string() + "_object.json")["world_from_object"], "world_from_object");
  EXPECT_LT((truth.objects[0].world_from_object.translation - expected.translation).norm(), 1e-9);
  EXPECT_LT(truth.objects[0].world_from_object.rotation.angularDistance(expected.rotation), 1e-9);
}

TEST_F(TextImport, BadFilesNameTheFileAndLeaveNoCapture) {
  const fs::path folder = Write("tum", "tum_bad");
  WriteFileAtomically(folder / "groundtruth.txt", "1305031102.175304 0 0 0 0 0 0\n");
  TumImportOptions options;
  options.camera = original_->camera;
  try {
    ImportTumRgbd(folder, options, dir_->path() / "bad_tum");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("groundtruth.txt: line 1: expected 'timestamp tx ty tz qx qy qz qw'"), std::string::npos)
        << error.what();
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "bad_tum"));
  const fs::path bop = Write("bop", "bop_bad") / "test" / "000001";
  fs::remove(bop / "rgb" / "000002.png");
  try {
    ImportBopScene(bop, {}, dir_->path() / "bad_bop");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("scene_camera.json: 2: no image rgb/000002.png"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "bad_bop"));
}

}  // namespace
}  // namespace mvf
