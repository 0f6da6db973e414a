#include "mvf/render/renderer.h"

#include <gtest/gtest.h>

#include "mvf/geometry/primitive.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

Camera TestCamera() {
  return Camera::Pinhole(160, 120, 150);
}

// A floor at z = 0 and a cuboid standing on it, seen from above at an angle.
struct BoxOnFloor {
  BoxOnFloor() {
    floor_shape = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, -0.01}), {4, 4, 0.02});
    box_shape = Primitive::Cuboid(
        Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())), {0, 0, 0.05}),
        {0.1, 0.15, 0.1});
    scene.AddMesh(floor_shape.ToMesh(), {1, 100});
    scene.AddMesh(box_shape.ToMesh(), {2, 2});
    scene.Commit();
  }
  Primitive floor_shape, box_shape;
  RenderScene scene;
};

TEST(RenderView, DepthMatchesAnalyticRayCastEverywhere) {
  BoxOnFloor world;
  Camera camera = TestCamera();
  camera.distortion = {-0.1, 0.02, 0.001, 0, 0};
  const Rigid3d world_from_camera = LookAt({0.3, -0.4, 0.5}, {0, 0, 0.03}, Eigen::Vector3d::UnitZ());
  const RenderedView view = RenderView(world.scene, camera, world_from_camera, RenderOptions());
  int box_pixels = 0;
  double max_error = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d direction = world_from_camera.rotation * camera.PixelToRay({u, v});
      std::optional<double> t_box = world.box_shape.IntersectRay(world_from_camera.translation, direction);
      std::optional<double> t_floor = world.floor_shape.IntersectRay(world_from_camera.translation, direction);
      ASSERT_TRUE(t_floor || t_box);
      const double expected = std::min(t_box.value_or(1e9), t_floor.value_or(1e9));
      max_error = std::max(max_error, std::abs(view.depth.at<float>(v, u) - expected));
      const bool on_box = t_box && *t_box <= expected;
      box_pixels += on_box;
      EXPECT_EQ(view.instance.at<std::uint16_t>(v, u), on_box ? 2 : 1);
    }
  }
  EXPECT_LT(max_error, 1e-5);
  EXPECT_GT(box_pixels, 500);
}

TEST(RenderView, ShadowsDarkenTheFloorBesideTheBox) {
  BoxOnFloor world;
  RenderOptions options;
  options.direction_to_light = Eigen::Vector3d(1, 0, 1).normalized();  // shadow falls towards -x
  options.ambient = 0.2;
  options.light_intensity = 0.8;
  const Camera camera = TestCamera();
  const Rigid3d world_from_camera = LookAt({0, -0.01, 1.0}, {0, 0, 0}, Eigen::Vector3d::UnitY());
  const RenderedView lit = RenderView(world.scene, camera, world_from_camera, options);
  auto floor_brightness = [&](const Eigen::Vector3d& point) {
    const Eigen::Vector2d pixel = camera.Project(world_from_camera.Inverse() * point);
    return lit.color.at<cv::Vec3f>(static_cast<int>(std::lround(pixel.y())),
                                   static_cast<int>(std::lround(pixel.x())))[1];
  };
  const float shadowed = floor_brightness({-0.12, 0, 0});
  const float sunny = floor_brightness({0.2, 0, 0});
  EXPECT_NEAR(shadowed / sunny, 0.2 / (0.2 + 0.8 * std::sqrt(0.5)), 0.02);
}

TEST(RenderView, SupersamplingAveragesEdges) {
  BoxOnFloor world;
  RenderOptions options;
  options.supersampling = 3;
  const Camera camera = TestCamera();
  const Rigid3d world_from_camera = LookAt({0.3, -0.4, 0.5}, {0, 0, 0.03}, Eigen::Vector3d::UnitZ());
  const RenderedView sharp = RenderView(world.scene, camera, world_from_camera, RenderOptions());
  const RenderedView smooth = RenderView(world.scene, camera, world_from_camera, options);
  // Same depth; colours differ only near edges and stay within the range of the sharp image.
  EXPECT_EQ(cv::norm(sharp.depth, smooth.depth, cv::NORM_INF), 0.0);
  double min_sharp, max_sharp, min_smooth, max_smooth;
  cv::minMaxLoc(sharp.color.reshape(1), &min_sharp, &max_sharp);
  cv::minMaxLoc(smooth.color.reshape(1), &min_smooth, &max_smooth);
  EXPECT_GE(min_smooth, min_sharp - 1e-6);
  EXPECT_LE(max_smooth, max_sharp + 1e-6);
  EXPECT_GT(cv::norm(sharp.color, smooth.color, cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace mvf
