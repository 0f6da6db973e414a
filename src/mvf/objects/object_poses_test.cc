#include "mvf/objects/object_poses.h"

#include <atomic>
#include <cmath>

#include <gtest/gtest.h>

#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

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

// A 1 m x 0.6 m table top (cloud points every 2 cm at z = 0.75, a floor at z = 0 beside it, and
// a counter top at the table's height 1 m past its edge) that four cameras look at: a box on it
// stays; one on the floor past its edge, one 1.4 m away on a wall's likeness, one on the counter
// and one under the table top go.
TEST(OnTheTable, ReportsOnlyWhatStandsOnTheTable) {
  PointCloud cloud;
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 30; ++j) cloud.points.emplace_back(-0.5 + 0.02 * i, -0.3 + 0.02 * j, 0.75);
  }
  for (int i = 0; i <= 45; ++i) cloud.points.emplace_back(0.6 + 0.02 * i, 0, 0);
  for (int i = 0; i <= 30; ++i) {
    for (int j = 0; j <= 20; ++j) cloud.points.emplace_back(1.5 + 0.02 * i, -0.2 + 0.02 * j, 0.75);
  }
  std::vector<Rigid3d> cameras;
  for (int k = 0; k < 4; ++k) {
    const double azimuth = M_PI / 2 * k;
    cameras.push_back(LookAt({0.6 * std::cos(azimuth), 0.6 * std::sin(azimuth), 1.3}, {0, 0, 0.75}, Eigen::Vector3d::UnitZ()));
  }
  const TablePlane table = TableOfPlane(Eigen::Vector4d(0, 0, 1, -0.75), cloud, 0.006, cameras);
  ASSERT_EQ(table.num_inliers, 51u * 31u + 31u * 21u);
  TriangleMesh mesh;
  mesh.vertices = {{-0.05, -0.03, 0}, {0.05, 0.03, 0.2}};  // the box's cuboid: 10 x 6 x 20 cm from its base
  mesh.triangles = {{0, 1, 0}};
  const std::vector<ObjectModel> models = {MakeObjectModel("box", mesh, Symmetry::kNone)};
  const auto at = [](const std::string& source, const Eigen::Vector3d& position) {
    FusedObject object;
    object.name = "box";
    object.source = source;
    object.world_from_object = Rigid3d(Eigen::Quaterniond::Identity(), position);
    return object;
  };
  const std::vector<FusedObject> objects = {at("on the table", {0.45, 0.25, 0.75}), at("on the floor", {0.8, 0, 0}),
                                            at("far", {1.9, 0.2, 0.9}), at("under", {0, 0, 0.5}),
                                            at("on the counter", {1.8, 0, 0.75})};
  std::vector<FusedObject> off;
  const std::vector<FusedObject> on = OnTheTable(objects, models, table, 0.05, &off);
  ASSERT_EQ(on.size(), 1u);
  EXPECT_EQ(on[0].source, "on the table");
  ASSERT_EQ(off.size(), 4u);
  EXPECT_EQ(off[0].source, "on the floor");
  // Just past the table's edge, within the margin: still on it.
  off.clear();
  EXPECT_EQ(OnTheTable({at("edge", {0.53, 0, 0.75})}, models, table, 0.05, &off).size(), 1u);
  EXPECT_EQ(OnTheTable({at("edge", {0.53, 0, 0.75})}, models, table, 0.0, &off).size(), 0u);
  // Without cameras the top is every inlier's hull, the counter's too.
  const TablePlane unlooked = TableOfPlane(Eigen::Vector4d(0, 0, 1, -0.75), cloud, 0.006, {});
  EXPECT_EQ(OnTheTable({at("on the counter", {1.8, 0, 0.75})}, models, unlooked, 0.05, &off).size(), 1u);
}

// Detections made ahead of Level 3 (scene/level_stage.h's KeypointsAhead) are made only in the
// frames whose SIFT pass exists, and Level 3 with them finds what it finds without them.
TEST(PrepareKeypoints, DetectsInTheFramesWithPassesAndChangesNothing) {
  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.num_frames = 3;
  synth.width = 320;
  synth.height = 240;
  synth.layout.num_primitives = 2;
  synth.supersampling = 1;
  synth.surface_spacing = 0.01;
  Synthesize(synth, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const std::vector<ObjectModel> models = LoadObjectModels(capture);
  const std::vector<cv::Mat> images = ReadCaptureImages(capture);
  ObjectPosesOptions options;
  options.detector = "keypoints";
  const SharedSift sift(images, *ImageSiftRequest(options.detection));
  sift.Frame(0);
  sift.Frame(2);
  EXPECT_EQ(sift.IfMade(1), nullptr);
  EXPECT_EQ(sift.IfMade(2), &sift.Frame(2));
  const std::atomic<bool> never_stop{false};
  PreparedKeypoints prepared = PrepareKeypoints(capture, models, images, options, &sift, never_stop);
  ASSERT_TRUE(prepared.detector);
  ASSERT_EQ(prepared.detections.size(), 3u);
  ASSERT_TRUE(prepared.detections[0] && prepared.detections[2]);
  EXPECT_FALSE(prepared.detections[1]);
  EXPECT_GE(prepared.detections[0]->size() + prepared.detections[2]->size(), 1u);  // something to compare
  EXPECT_EQ(sift.IfMade(1), nullptr);  // it made no pass

  std::vector<Rigid3d> poses;
  for (const CaptureFrame& frame : capture.frames) poses.push_back(frame.world_from_camera);
  const ObjectPosesResult alone = EstimateObjectPoses(capture, models, images, poses, {}, options, {}, {}, &sift);
  const ObjectPosesResult ahead =
      EstimateObjectPoses(capture, models, images, poses, {}, options, {}, {}, &sift, cv::Mat(), std::move(prepared));
  EXPECT_EQ(ahead.frames_beforehand, 2);
  EXPECT_EQ(ahead.setup_s, 0);
  for (std::size_t f = 0; f < 3; ++f) {
    ASSERT_EQ(ahead.detections[f].size(), alone.detections[f].size());
    for (std::size_t d = 0; d < alone.detections[f].size(); ++d) {
      EXPECT_EQ(ahead.detections[f][d].object, alone.detections[f][d].object);
      EXPECT_EQ(ahead.detections[f][d].keypoints_px[8], alone.detections[f][d].keypoints_px[8]);
    }
  }
  ASSERT_EQ(ahead.objects.size(), alone.objects.size());
  for (std::size_t o = 0; o < alone.objects.size(); ++o) {
    EXPECT_EQ(ahead.objects[o].world_from_object.translation, alone.objects[o].world_from_object.translation);
  }
}

}  // namespace
}  // namespace mvf
