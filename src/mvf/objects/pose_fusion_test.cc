#include "mvf/objects/pose_fusion.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A 6 x 10 x 16 cm box (or a can, symmetric about z) in the object frame.
ObjectModel Box() { return MakeObjectModel("box", MakeBoxMesh({0.06, 0.10, 0.16}), Symmetry::kNone); }
ObjectModel Can() {
  return MakeObjectModel("can", MakeCylinderMesh(0.035, 0.11, 32), Symmetry::kCylindrical);
}

// `n` views on a ring 45 cm around and 35 cm above the origin, looking at it.
std::vector<DetectionView> Ring(int n) {
  std::vector<DetectionView> views(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    views[i].camera = Camera::Pinhole(640, 480, 600);
    views[i].world_from_camera = LookAt({0.45 * std::cos(a), 0.45 * std::sin(a), 0.35}, {0, 0, 0.05}, {0, 0, 1});
  }
  return views;
}

// The detection of `model` at `world_from_object` in `view`, with Gaussian pixel noise.
CuboidDetection Detect(const DetectionView& view, const ObjectModel& model, const Rigid3d& world_from_object,
                       double noise_px, Rng& rng) {
  CuboidDetection detection;
  detection.object = model.name;
  const Rigid3d camera_from_object = view.world_from_camera.Inverse() * world_from_object;
  for (int k = 0; k < kNumCuboidKeypoints; ++k) {
    detection.keypoints_px[k] = view.camera.Project(camera_from_object * model.keypoints[k]) +
                                Eigen::Vector2d(rng.Normal(0, noise_px), rng.Normal(0, noise_px));
    detection.confidence[k] = 0.9;
  }
  return detection;
}

const Rigid3d kPose = Rigid3d::FromRotationVector({0.2, -0.1, 0.7}, {0.02, -0.01, 0.08});

TEST(FusePoses, NoiselessDetectionsGiveTheExactPose) {
  Rng rng(testing::TestSeed());
  std::vector<DetectionView> views = Ring(12);
  for (DetectionView& view : views) view.detections.push_back(Detect(view, Box(), kPose, 0, rng));
  const PoseFusionResult result = FusePoses(views, {Box()}, {});
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_THAT(result.objects[0].world_from_object, testing::Rigid3dNear(kPose, 0.01, 1e-5));
  EXPECT_EQ(result.objects[0].views, 12);
  EXPECT_LT(result.objects[0].rms_reprojection_px, 0.01);
}

TEST(FusePoses, RejectsOutlierDetections) {
  Rng rng(testing::TestSeed());
  std::vector<DetectionView> views = Ring(20);
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (v % 4 == 1) {
      // A wrong pose of the right object near the right place, and a false detection elsewhere.
      const Rigid3d wrong = Rigid3d::FromRotationVector(rng.NormalVector3(1.0), kPose.translation + rng.NormalVector3(0.01));
      views[v].detections.push_back(Detect(views[v], Box(), wrong, 2, rng));
      const double a = rng.Uniform(0, 2 * M_PI), r = rng.Uniform(0.15, 0.3);
      const Rigid3d elsewhere({1, 0, 0, 0}, {r * std::cos(a), r * std::sin(a), 0});
      views[v].detections.push_back(Detect(views[v], Box(), elsewhere, 2, rng));
    } else {
      CuboidDetection detection = Detect(views[v], Box(), kPose, 2, rng);
      if (v % 4 == 2) std::swap(detection.keypoints_px[0], detection.keypoints_px[6]);  // swapped corners
      views[v].detections.push_back(detection);
    }
  }
  const PoseFusionResult result = FusePoses(views, {Box()}, {});
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_THAT(result.objects[0].world_from_object, testing::Rigid3dNear(kPose, 1.0, 0.003));
  EXPECT_LE(result.objects[0].views, 10);  // only the clean views support it
}

TEST(FusePoses, SeparatesTwoInstancesOfOneClass) {
  Rng rng(testing::TestSeed());
  std::vector<DetectionView> views = Ring(16);
  const Rigid3d second = Rigid3d::FromRotationVector({0, 0, -0.5}, {-0.06, 0.07, 0.08});
  for (DetectionView& view : views) {
    view.detections.push_back(Detect(view, Box(), kPose, 1, rng));
    view.detections.push_back(Detect(view, Box(), second, 1, rng));
  }
  const PoseFusionResult result = FusePoses(views, {Box()}, {});
  ASSERT_EQ(result.objects.size(), 2u);
  const bool first_is_kpose = (result.objects[0].world_from_object.translation - kPose.translation).norm() < 0.01;
  const Rigid3d& a = result.objects[first_is_kpose ? 0 : 1].world_from_object;
  const Rigid3d& b = result.objects[first_is_kpose ? 1 : 0].world_from_object;
  EXPECT_THAT(a, testing::Rigid3dNear(kPose, 0.5, 0.002));
  EXPECT_THAT(b, testing::Rigid3dNear(second, 0.5, 0.002));
}

TEST(FusePoses, SymmetricObjectAgreesOnItsAxisWhateverTheSpinOfEachView) {
  Rng rng(testing::TestSeed());
  std::vector<DetectionView> views = Ring(12);
  for (DetectionView& view : views) {
    // Each view's detector picks its own turn about the can's axis.
    const Rigid3d spun = kPose * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(rng.Uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ())),
                                         Eigen::Vector3d::Zero());
    view.detections.push_back(Detect(view, Can(), spun, 1, rng));
  }
  const PoseFusionResult result = FusePoses(views, {Can()}, {});
  ASSERT_EQ(result.objects.size(), 1u);
  const Rigid3d& fused = result.objects[0].world_from_object;
  const double axis_deg = std::acos(std::clamp((fused.rotation * Eigen::Vector3d::UnitZ()).dot(kPose.rotation * Eigen::Vector3d::UnitZ()), -1.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(axis_deg, 1.0);
  EXPECT_LT((fused.translation - kPose.translation).norm(), 0.002);
  EXPECT_EQ(result.objects[0].views, 12);  // every view fits with its own turn
}

}  // namespace
}  // namespace mvf
