#include "mvf/objects/textured_model_detector.h"

#include <gtest/gtest.h>

#include "mvf/objects/cuboid_pnp.h"
#include "mvf/render/renderer.h"
#include "mvf/synth/known_objects.h"
#include "mvf/synth/texture.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Two instances of a procedural grocery box on a wooden table, seen from 50 cm above. The worst
// of the 9 keypoints (the corners lie past the textured faces' features): 0.6 and 2.1 px.
TEST(TexturedModelDetector, FindsTwoInstancesWithKeypointsWithinTwoAndAHalfPixelsFromItsOwnOrASharedPass) {
  Rng rng(testing::TestSeed());
  const KnownModel box = MakeGroceryBox("box", rng);
  const ObjectModel model = MakeObjectModel("box", box.mesh, Symmetry::kNone);
  const double half_height = 0.5 * model.cuboid.sizes().z();
  const std::vector<Rigid3d> poses = {
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())), {-0.09, 0.0, half_height}),
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitZ())), {0.1, 0.03, half_height})};
  RenderScene scene;
  TriangleMesh table = MakeBoxMesh({1.0, 1.0, 0.02});
  table.Transform(Rigid3d({1, 0, 0, 0}, {0, 0, -0.01}));
  table.materials = {Material{"wood", Eigen::Vector3f::Constant(0.6f), MakeWoodTexture(512, rng)}};
  scene.AddMesh(table, {0, 0, true});
  for (const Rigid3d& pose : poses) {
    TriangleMesh mesh = box.mesh;
    mesh.Transform(pose);
    scene.AddMesh(mesh, {1, 1, true});
  }
  scene.Commit();
  const Camera camera = Camera::Pinhole(640, 480, 610);
  const Rigid3d world_from_camera = LookAt({0.05, -0.3, 0.42}, {0, 0, 0}, {0, 0, 1});
  RenderOptions render;
  render.supersampling = 2;
  cv::Mat image;
  RenderView(scene, camera, world_from_camera, render).color.convertTo(image, CV_8UC3, 255);

  const TexturedModelDetector detector({model}, {});
  EXPECT_GT(detector.NumTemplateFeatures(), 1000);
  // With a pass of its own, and with the image's pass shared with Level 1's matching (more
  // features at a lower threshold), it finds the same.
  const SiftRequest matching{3000, 0.008, TexturedModelDetectorOptions().sift_max_image_size};
  const SiftFeatures shared_pass = DetectSift(image, matching.Covering(TexturedModelDetectorOptions().ImageSift()));
  for (const SiftFeatures* sift : {static_cast<const SiftFeatures*>(nullptr), &shared_pass}) {
    SCOPED_TRACE(sift ? "shared pass" : "own pass");
    const std::vector<CuboidDetection> detections = detector.Detect(0, image, camera, sift);
    ASSERT_EQ(detections.size(), 2u);
    std::vector<bool> found(poses.size(), false);
    for (const CuboidDetection& d : detections) {
      EXPECT_EQ(d.object, "box");
      EXPECT_EQ(d.NumPresent(), kNumCuboidKeypoints);
      EXPECT_GT(d.confidence[8], 0.8);
      for (std::size_t i = 0; i < poses.size(); ++i) {
        const Rigid3d camera_from_object = world_from_camera.Inverse() * poses[i];
        double worst = 0;
        for (int k = 0; k < kNumCuboidKeypoints; ++k) {
          worst = std::max(worst, (d.keypoints_px[k] - camera.Project(camera_from_object * model.keypoints[k])).norm());
        }
        if (worst < 2.5) found[i] = true;
      }
    }
    EXPECT_TRUE(found[0] && found[1]);
  }
}

}  // namespace
}  // namespace mvf
