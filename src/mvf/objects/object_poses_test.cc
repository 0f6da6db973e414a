#include "mvf/objects/object_poses.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

// A detection whose present keypoints are at `pixels` (the rest missing).
CuboidDetection DetectionAt(const std::string& name, const std::vector<Eigen::Vector2d>& pixels) {
  CuboidDetection detection;
  detection.object = name;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    detection.keypoints_px[k] = pixels[k];
    detection.confidence[k] = 0.9;
  }
  return detection;
}

// The gripper's corner is masked (x < 100, y >= 300 of 640x480): a detection with most of its
// keypoints there goes, one the gripper hides in part stays, and keypoints outside the image do
// not count.
TEST(WithoutMaskedDetections, DropsDetectionsMostlyOnWhatIsRigidToTheCamera) {
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 300, 100, 180)).setTo(0);
  const std::vector<CuboidDetection> detections = {
      DetectionAt("on the gripper", {{10, 310}, {50, 400}, {90, 470}, {200, 200}}),
      DetectionAt("partly hidden", {{50, 310}, {150, 310}, {150, 250}, {50, 250}}),
      DetectionAt("at the edge", {{-20, 400}, {-5, 350}, {-30, 320}, {20, 330}, {300, 100}, {310, 100}}),
  };
  const std::vector<CuboidDetection> kept = WithoutMaskedDetections(detections, mask);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].object, "partly hidden");
  EXPECT_EQ(kept[1].object, "at the edge");  // 1 of its 3 keypoints in the image is masked
  EXPECT_EQ(WithoutMaskedDetections(detections, cv::Mat()).size(), 3u);
}

}  // namespace
}  // namespace mvf
