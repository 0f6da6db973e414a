#include "mvf/io/detection_io.h"

#include <fstream>

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(DetectionFile, RoundTripKeepsKeypointsConfidencesAndMissingOnes) {
  testing::ScopedTempDir dir;
  CuboidDetection d;
  d.object = "Ketchup";
  for (int k = 0; k < kNumCuboidKeypoints; ++k) {
    d.keypoints_px[k] = Eigen::Vector2d(100.25 + k, 200.5 - k);
    d.confidence[k] = k == 3 ? 0 : 0.1 * (k + 1);
  }
  const std::filesystem::path file = DetectionFilePath(dir.path(), "images/000012.png");
  EXPECT_EQ(file.filename(), "000012.json");
  WriteDetectionFile(file, "images/000012.png", {d});
  const std::vector<CuboidDetection> read = ReadDetectionFile(file, {"Ketchup"});
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].object, "Ketchup");
  for (int k = 0; k < kNumCuboidKeypoints; ++k) {
    EXPECT_EQ(read[0].Has(k), k != 3);
    if (k == 3) continue;
    EXPECT_THAT(read[0].keypoints_px[k], testing::MatrixNear(d.keypoints_px[k], 1e-12));
    EXPECT_DOUBLE_EQ(read[0].confidence[k], d.confidence[k]);
  }
}

TEST(DetectionFile, ConfidenceDefaultsToOneAndBadInputNamesFileAndField) {
  testing::ScopedTempDir dir;
  const std::filesystem::path file = dir.path() / "a.json";
  std::ofstream(file) << R"({"format": "mvfusion-detections/1", "detections": [
      {"name": "Box", "keypoints": [[1,2],[3,4],[5,6],[7,8],null,null,null,null,[9,10]]}]})";
  const std::vector<CuboidDetection> read = ReadDetectionFile(file, {"Box"});
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].NumPresent(), 5);
  EXPECT_DOUBLE_EQ(read[0].confidence[8], 1.0);
  try {
    ReadDetectionFile(file, {"Can"});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("a.json: detections[0].name: 'Box' is not a known object"));
  }
  std::ofstream(file) << R"({"format": "mvfusion-detections/1", "detections": [{"name": "Box", "keypoints": [[1,2]]}]})";
  EXPECT_THROW(ReadDetectionFile(file, {"Box"}), std::runtime_error);
}

}  // namespace
}  // namespace mvf
