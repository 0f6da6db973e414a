#include "mvf/shapes/depth_refinement.h"

#include <gtest/gtest.h>

#include "mvf/shapes/primitive_fitting.h"
#include "mvf/synth/primitive_scene.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

PrimitiveScene Scene() {
  PrimitiveScene scene;
  const double z = scene.table_height;
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.06, 0, z + 0.05}), {0.08, 0.1, 0.1}));
  scene.objects.push_back(Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.08, 0.05, z + 0.06}), 0.035, 0.12));
  return scene;
}

struct DepthScore {
  double median_error_m = 0, share_within_5mm = 0, floating_share = 0;
};

// Against the exact depth, over the pixels where the scene has one.
DepthScore Score(const cv::Mat& depth, const cv::Mat& truth) {
  std::vector<double> errors;
  int floating = 0;
  for (int v = 0; v < truth.rows; ++v) {
    for (int u = 0; u < truth.cols; ++u) {
      const float t = truth.at<float>(v, u), d = depth.at<float>(v, u);
      if (t == 0) continue;
      errors.push_back(d == 0 ? INFINITY : std::abs(d - t));
      floating += d > 0 && d < t - 0.02;
    }
  }
  std::vector<double> sorted = errors;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  DepthScore score;
  score.median_error_m = sorted[sorted.size() / 2];
  score.share_within_5mm = std::count_if(errors.begin(), errors.end(), [](double e) { return e < 0.005; }) /
                           static_cast<double>(errors.size());
  score.floating_share = floating / static_cast<double>(errors.size());
  return score;
}

TEST(RefineDepth, TablePlaneVirtualDepthAndObjectBottoms) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = Scene();
  PointCloud cloud = SampleScene(scene, 0.003, 0.001, rng);
  // Holes, as stereo leaves them, and floating specks.
  PointCloud holed;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (rng.Bernoulli(0.25)) continue;
    holed.points.push_back(cloud.points[i]);
  }
  for (int i = 0; i < 300; ++i) {
    holed.points.push_back(Eigen::Vector3f(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(0.8, 1.0)));
  }
  // Foreground fattening: a dense halo 4-8 mm beside the box's -x face, 2-9 cm up.
  int halo = 0;
  for (double y = -0.05; y <= 0.05; y += 0.002) {
    for (double h = 0.02; h <= 0.09; h += 0.002) {
      for (double dx : {0.004, 0.006, 0.008}) {
        holed.points.emplace_back(float(-0.1 - dx), float(y), float(0.75 + h));
        ++halo;
      }
    }
  }
  const std::vector<Rigid3d> poses = CirclePoses(scene, 16, 0.35, 0.35);
  const std::vector<Camera> cameras(poses.size(), Camera::Pinhole(640, 480, 600));
  // Level 1's depth maps: here the exact ones, of every other frame.
  std::vector<FusedDepthMap> depth_maps;
  for (int frame = 0; frame < 16; frame += 2) depth_maps.push_back({frame, RenderSceneDepth(scene, cameras[frame], poses[frame])});
  DepthRefinementOptions options;
  options.max_views = 16;
  const DepthRefinementResult result = RefineDepth(holed, cameras, poses, depth_maps, options);
  int halo_left = 0;
  for (const Eigen::Vector3f& p : result.object_cloud.points) halo_left += p.x() < -0.103 && std::abs(p.y()) <= 0.05;
  EXPECT_LT(halo_left, 0.05 * halo);
  EXPECT_GT(result.num_free_space_points, 0.9 * halo);
  ASSERT_TRUE(result.table);
  for (const Eigen::Vector3d& corner : {Eigen::Vector3d(-0.4, -0.4, 0.75), Eigen::Vector3d(0.4, 0.4, 0.75)}) {
    EXPECT_LT(std::abs(result.table->Height(corner)), 0.002);
  }
  // Object points 6-14 mm above the table (between the two thresholds) survive.
  int low_before = 0, low_after = 0;
  for (const Eigen::Vector3f& p : holed.points) low_before += p.z() > 0.756 && p.z() < 0.764;
  for (const Eigen::Vector3f& p : result.object_cloud.points) low_after += p.z() > 0.756 && p.z() < 0.764;
  EXPECT_GT(low_before, 50);
  EXPECT_GE(low_after, 0.9 * low_before);
  // The floating specks are gone from the object points.
  int specks = 0;
  for (const Eigen::Vector3f& p : result.object_cloud.points) {
    bool on_object = false;
    for (const Primitive& object : scene.objects) on_object |= std::abs(object.SignedDistance(p.cast<double>())) < 0.005;
    specks += !on_object;
  }
  EXPECT_LT(specks, 10);
  ASSERT_EQ(result.views.size(), 16u);
  double refined_within = 0, raw_within = 0;
  for (const VirtualView& view : result.views) {
    const cv::Mat truth = RenderSceneDepth(scene, view.camera, view.world_from_camera);
    const DepthScore refined = Score(view.depth, truth), raw = Score(view.raw_depth, truth);
    EXPECT_LT(refined.median_error_m, 0.0015);
    // Floating pixels: only where the splat widens the silhouettes.
    EXPECT_LT(refined.floating_share, 0.015);
    refined_within += refined.share_within_5mm / result.views.size();
    raw_within += raw.share_within_5mm / result.views.size();
  }
  EXPECT_GT(refined_within, 0.97);
  EXPECT_GT(refined_within, raw_within + 0.02);
}

// Normals as Level 1 gives them (from +-1 pixel differences: tens of degrees off) are estimated
// again from the points' neighbourhoods, facing the same way.
TEST(RefineDepth, ObjectNormalsFromTheirNeighbourhoods) {
  Rng rng(testing::TestSeed());
  const PrimitiveScene scene = Scene();
  PointCloud cloud = SampleScene(scene, 0.002, 0.0005, rng);
  for (Eigen::Vector3f& n : cloud.normals) n = (n + rng.NormalVector3(0.5).cast<float>()).normalized();
  auto consistent = [&](const PointCloud& objects) {
    std::vector<Eigen::Vector3d> points, normals;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      points.push_back(objects.points[i].cast<double>());
      normals.push_back(objects.normals[i].cast<double>());
    }
    double share = 0;
    for (const Primitive& object : scene.objects) {
      share += NormalConsistentShare(object, points, normals, 0.003, std::cos(20 * M_PI / 180));
    }
    return share;
  };
  const std::vector<Rigid3d> poses = CirclePoses(scene, 4, 0.35, 0.35);
  const std::vector<Camera> cameras(poses.size(), Camera::Pinhole(320, 240, 300));
  DepthRefinementOptions options;
  options.normal_radius_m = 0;
  const double before = consistent(RefineDepth(cloud, cameras, poses, {}, options).object_cloud);
  options.normal_radius_m = 0.006;
  const DepthRefinementResult result = RefineDepth(cloud, cameras, poses, {}, options);
  ASSERT_GT(result.object_cloud.size(), 1000u);
  EXPECT_LT(before, 0.5);
  EXPECT_GT(consistent(result.object_cloud), 0.85);
}

}  // namespace
}  // namespace mvf
