#include "mvf/shapes/primitive_segmentation.h"

#include <gtest/gtest.h>

#include "mvf/synth/primitive_scene.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Two boxes touching along x = 0 (1 mm apart, different heights, fronts 2 cm apart) and a
// cylinder.
PrimitiveScene TouchingScene() {
  PrimitiveScene scene;
  const double z = scene.table_height;
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.0405, 0, z + 0.04}), {0.08, 0.1, 0.08}));
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.0305, 0.02, z + 0.06}), {0.06, 0.1, 0.12}));
  scene.objects.push_back(Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.0, 0.15, z + 0.06}), 0.035, 0.12));
  return scene;
}

// Which true object most pixels of a mask belong to, and that share.
std::pair<int, double> Dominant(const cv::Mat& mask, const std::vector<cv::Mat>& truth) {
  int best = -1;
  double best_share = 0;
  const double total = cv::countNonZero(mask);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double share = cv::countNonZero(mask & truth[k]) / total;
    if (share > best_share) {
      best_share = share;
      best = static_cast<int>(k);
    }
  }
  return {best, best_share};
}

TEST(GeometricSegmenter, KeepsTouchingBoxesApartAndLabelsTheCylinder) {
  const PrimitiveScene scene = TouchingScene();
  const Camera camera = Camera::Pinhole(320, 240, 300);
  const GeometricSegmenter segmenter({});
  int views_checked = 0;
  for (const Rigid3d& pose : CirclePoses(scene, 6, 0.35, 0.35)) {
    VirtualView view{0, camera, pose, {}, RenderSceneDepth(scene, camera, pose)};
    // Per-object masks: where rendering the object alone gives the scene's depth, in front of
    // the bare table (or of nothing).
    const cv::Mat bare = RenderSceneDepth(PrimitiveScene{scene.table_height, scene.table_half_size, {}}, camera, pose);
    std::vector<cv::Mat> truth;
    for (const Primitive& object : scene.objects) {
      PrimitiveScene alone = scene;
      alone.objects = {object};
      const cv::Mat depth = RenderSceneDepth(alone, camera, pose);
      truth.push_back((cv::abs(depth - view.depth) < 1e-6) & (depth > 0) & ((bare == 0) | (depth < bare - 1e-4)));
    }
    const std::vector<SegmentedInstance> instances = segmenter.Segment(view, ComputeViewSurface(view, {}), SceneTable(scene));
    std::vector<int> claimed(scene.objects.size(), 0);
    for (const SegmentedInstance& instance : instances) {
      const auto [object, share] = Dominant(instance.mask, truth);
      ASSERT_GE(object, 0);
      EXPECT_GT(share, 0.9) << "an instance mixes objects: view " << views_checked << " object " << object << " pixels " << cv::countNonZero(instance.mask);
      if (cv::countNonZero(instance.mask) > 0.3 * cv::countNonZero(truth[object])) ++claimed[object];
      if (object == 2) {
        EXPECT_EQ(instance.label, PrimitiveClass::kCylinder);
      }
    }
    for (std::size_t k = 0; k < scene.objects.size(); ++k) EXPECT_EQ(claimed[k], 1) << "object " << k;
    ++views_checked;
  }
  EXPECT_EQ(views_checked, 6);
}

}  // namespace
}  // namespace mvf
