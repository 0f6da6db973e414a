#include "mvf/synth/detection_simulator.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(SimulateDetections, NoiseMissingAndOutlierRatesAreAsAsked) {
  Rng rng(testing::TestSeed());
  const Camera camera = Camera::Pinhole(640, 480, 600);
  TrueObjectInView object;
  object.name = "box";
  object.camera_from_object = Rigid3d::FromRotationVector({0.3, 0.2, 0.1}, {0, 0, 0.6});
  object.keypoints_in_object = CuboidKeypoints(Eigen::AlignedBox3d(Eigen::Vector3d(-0.03, -0.05, -0.08),
                                                                   Eigen::Vector3d(0.03, 0.05, 0.08)));
  object.visible_pixels = 5000;
  DetectionNoiseOptions options;
  options.swap_rate = 0;
  int detections = 0, present = 0, outliers = 0;
  double squared = 0;
  int inlier_keypoints = 0;
  constexpr int kTrials = 4000;
  for (int trial = 0; trial < kTrials; ++trial) {
    for (const CuboidDetection& d : SimulateDetections(camera, {object}, options, rng)) {
      ++detections;
      present += d.NumPresent();
      double error = 0;
      int n = 0;
      for (int k = 0; k < kNumCuboidKeypoints; ++k) {
        if (!d.Has(k)) continue;
        error += (d.keypoints_px[k] - camera.Project(object.camera_from_object * object.keypoints_in_object[k])).squaredNorm();
        ++n;
      }
      if (error / n > 30 * 30) {
        ++outliers;
      } else {
        squared += error;
        inlier_keypoints += n;
      }
    }
  }
  EXPECT_NEAR(detections / double(kTrials), 0.9, 0.02);  // missed views
  EXPECT_NEAR(outliers / double(detections), 0.1, 0.02);
  EXPECT_NEAR(present / double(detections * kNumCuboidKeypoints), 0.8, 0.02);
  EXPECT_NEAR(std::sqrt(squared / (2 * inlier_keypoints)), 3.0, 0.1);  // per coordinate
}

TEST(SimulateDetections, BarelyVisibleObjectsAreNotDetected) {
  Rng rng(testing::TestSeed());
  TrueObjectInView object;
  object.name = "box";
  object.camera_from_object = Rigid3d({1, 0, 0, 0}, {0, 0, 0.6});
  object.keypoints_in_object = CuboidKeypoints(Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05)));
  object.visible_pixels = 100;
  DetectionNoiseOptions options;
  options.missed_view_rate = 0;
  EXPECT_TRUE(SimulateDetections(Camera::Pinhole(640, 480, 600), {object}, options, rng).empty());
}

}  // namespace
}  // namespace mvf
