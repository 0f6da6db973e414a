#include "mvf/recon/depth_fusion.h"
#include "mvf/recon/surface_mesh.h"

#include <gtest/gtest.h>

#include "mvf/eval/camera_errors.h"
#include "mvf/util/random.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

Camera TestCamera() {
  return Camera::Pinhole(160, 120, 150);
}

// Depth maps of the plane z = 0 from cameras around (0, 0, 0.5), with Gaussian depth noise.
std::vector<FusionView> PlaneViews(double noise_m, Rng& rng) {
  const std::vector<Eigen::Vector3d> centres = {
      {0, -0.3, 0.45}, {0.06, -0.29, 0.46}, {-0.06, -0.29, 0.44}, {0, -0.25, 0.5}, {0.04, -0.33, 0.42}};
  std::vector<FusionView> views;
  for (const Eigen::Vector3d& centre : centres) {
    FusionView view;
    view.camera = TestCamera();
    view.world_from_camera = LookAt(centre, {0, 0, 0}, Eigen::Vector3d::UnitZ());
    view.depth = cv::Mat::zeros(view.camera.height, view.camera.width, CV_32F);
    view.color = cv::Mat(view.depth.size(), CV_8UC3, cv::Scalar(10, 20, 30));
    for (int v = 0; v < view.camera.height; ++v) {
      for (int u = 0; u < view.camera.width; ++u) {
        const Eigen::Vector3d direction = view.world_from_camera.rotation * view.camera.PixelToRay({u, v});
        const double t = -centre.z() / direction.z();  // the ray's z-depth at the plane
        if (t > 0) view.depth.at<float>(v, u) = static_cast<float>(t + rng.Normal(0, noise_m));
      }
    }
    views.push_back(std::move(view));
  }
  for (std::size_t i = 0; i < views.size(); ++i) {
    for (std::size_t j = 0; j < views.size(); ++j) {
      if (i != j) views[i].neighbours.push_back(static_cast<int>(j));
    }
  }
  return views;
}

TEST(FuseDepthMaps, KeepsConsistentPixelsAveragesTheirNoiseAndRejectsAnOutlierPatch) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0.0005, rng);
  // A patch 5 cm in front of the plane in view 0 only.
  const cv::Rect patch(60, 40, 30, 30);
  views[0].depth(patch) -= 0.05f;
  FusionOptions options;
  options.voxel_size_m = 0;  // keep every fused pixel to check them one by one
  options.outlier_neighbours = 0;
  const FusionResult result = FuseDepthMaps(views, options);
  ASSERT_EQ(result.fused_depth.size(), views.size());
  EXPECT_EQ(cv::countNonZero(result.fused_depth[0](patch)), 0);
  EXPECT_GT(result.num_consistent_pixels, 0.6 * 5 * 160 * 120);
  double sum_sq = 0, max_abs = 0;
  for (const Eigen::Vector3f& p : result.cloud.points) {
    sum_sq += p.z() * p.z();
    max_abs = std::max(max_abs, std::abs(static_cast<double>(p.z())));
  }
  // Each fused point averages at least three noisy depths: its error is well below the 0.5 mm
  // noise of one depth map (and none is the outlier).
  EXPECT_LT(std::sqrt(sum_sq / result.cloud.size()), 0.0004);
  EXPECT_LT(max_abs, 0.003);
  ASSERT_TRUE(result.cloud.HasNormals() && result.cloud.HasColors());
  std::vector<double> normal_errors_deg;
  for (const Eigen::Vector3f& n : result.cloud.normals) {
    normal_errors_deg.push_back(std::acos(std::min(1.0f, n.z())) * 180 / M_PI);
  }
  // Per-pixel gradients of 0.5 mm noise over 1.7 mm pixels, but facing up.
  EXPECT_LT(ComputeErrorStats(normal_errors_deg).median, 20);
  EXPECT_LT(ComputeErrorStats(normal_errors_deg).max, 90);
  EXPECT_NEAR(result.cloud.colors[0].x(), 30 / 255.0, 1e-6);  // RGB from the BGR image
}

TEST(FuseDepthMaps, DownsamplesToOnePointPerVoxelWithAveragedNormals) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0.0005, rng);
  FusionOptions options;
  options.voxel_size_m = 0.005;
  const FusionResult result = FuseDepthMaps(views, options);
  ASSERT_GT(result.cloud.size(), 1000u);
  // One point per occupied 5 mm voxel of the plane: no more than its area holds.
  Eigen::AlignedBox2f extent;
  std::vector<double> normal_errors_deg;
  for (std::size_t i = 0; i < result.cloud.size(); ++i) {
    extent.extend(result.cloud.points[i].head<2>());
    const Eigen::Vector3f& n = result.cloud.normals[i];
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
    normal_errors_deg.push_back(std::acos(std::min(1.0f, n.z())) * 180 / M_PI);
  }
  EXPECT_LT(result.cloud.size(), extent.volume() / (0.005 * 0.005));
  EXPECT_GT(result.num_consistent_pixels, 5 * result.cloud.size());
  // Averaging the pixels of a voxel smooths the normals.
  EXPECT_LT(ComputeErrorStats(normal_errors_deg).median, 8);
}

TEST(FuseDepthMaps, WithoutConsistencyCheckKeepsEveryPixel) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0.0005, rng);
  views[0].depth(cv::Rect(60, 40, 30, 30)) -= 0.05f;
  FusionOptions options;
  options.min_consistent_views = 0;
  options.voxel_size_m = 0;
  options.outlier_neighbours = 0;
  const FusionResult result = FuseDepthMaps(views, options);
  EXPECT_EQ(cv::countNonZero(result.fused_depth[0]), cv::countNonZero(views[0].depth));
}

TEST(FuseDepthMaps, TheFreeSpaceTestDropsASurfaceTheOtherViewsSeePast) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0.0005, rng);
  // A 6 cm square 5 cm above the plane in views 0 and 1 only (they confirm each other, as two
  // neighbours bleeding the same foreground do); views 2-4 see the plane through it.
  for (int k = 0; k < 2; ++k) {
    FusionView& view = views[k];
    const Eigen::Vector3d centre = view.world_from_camera.translation;
    for (int v = 0; v < view.camera.height; ++v) {
      for (int u = 0; u < view.camera.width; ++u) {
        const Eigen::Vector3d direction = view.world_from_camera.rotation * view.camera.PixelToRay({u, v});
        const double t = (0.05 - centre.z()) / direction.z();
        const Eigen::Vector3d p = centre + t * direction;
        if (std::abs(p.x()) < 0.03 && std::abs(p.y()) < 0.03) view.depth.at<float>(v, u) = static_cast<float>(t);
      }
    }
  }
  FusionOptions options;
  options.voxel_size_m = 0;
  options.outlier_neighbours = 0;
  auto raised = [](const FusionResult& result) {
    int n = 0;
    for (const Eigen::Vector3f& p : result.cloud.points) n += p.z() > 0.04f;
    return n;
  };
  EXPECT_GT(raised(FuseDepthMaps(views, options)), 300);  // off by default: views 0 and 1 agree
  options.max_free_space_violations = 0;
  const FusionResult checked = FuseDepthMaps(views, options);
  EXPECT_EQ(raised(checked), 0);
  EXPECT_GT(checked.num_consistent_pixels, 0.6 * 5 * 160 * 120);  // the plane stays
}

TEST(FuseDepthMaps, TheFusedMeanWeightsEachDepthByItsMatchingCost) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0, rng);
  const cv::Mat exact = views[0].depth.clone();
  // View 0 matched well (cost 0); the other four put the plane 2 mm further away and matched
  // worse (cost 0.4): still within the 1% agreement, so all five are averaged.
  views[0].cost = cv::Mat::zeros(exact.size(), CV_32F);
  for (std::size_t k = 1; k < views.size(); ++k) {
    cv::add(views[k].depth, cv::Scalar(0.002), views[k].depth, views[k].depth > 0);
    views[k].cost = cv::Mat(exact.size(), CV_32F, cv::Scalar(0.4f));
  }
  FusionOptions options;
  options.voxel_size_m = 0;
  options.outlier_neighbours = 0;
  options.weight_by_cost = true;
  auto mean_offset_mm = [&](const FusionResult& result) {
    const cv::Mat kept = result.fused_depth[0] > 0;
    EXPECT_GT(cv::countNonZero(kept), 0.8 * cv::countNonZero(exact));
    return 1000 * cv::mean(result.fused_depth[0] - exact, kept)[0];
  };
  // Weights 1 / (cost + 0.01): 100 for view 0, 2.4 for each of the others.
  EXPECT_LT(mean_offset_mm(FuseDepthMaps(views, options)), 0.3);
  options.weight_by_cost = false;
  EXPECT_GT(mean_offset_mm(FuseDepthMaps(views, options)), 1.2);  // about 4 of 5 times 2 mm
}

// The mesh shares this test's scenes (surface_mesh.h integrates the views fusion checked).
TEST(MeshFromDepthMaps, AveragesTheViewsIntoAnUpFacingPlaneAndDropsASpeck) {
  Rng rng(testing::TestSeed());
  std::vector<FusionView> views = PlaneViews(0.0005, rng);
  views[0].depth(cv::Rect(60, 40, 3, 3)) -= 0.05f;  // a speck 5 cm in front of the plane, in view 0 only
  auto max_height = [](const SurfaceMesh& mesh) {
    double max_abs = 0;
    for (const Eigen::Vector3f& p : mesh.mesh.vertices) max_abs = std::max(max_abs, std::abs(static_cast<double>(p.z())));
    return max_abs;
  };
  SurfaceMeshOptions keep_specks;
  keep_specks.min_component_triangles = 0;
  EXPECT_GT(max_height(MeshFromDepthMaps(views, keep_specks)), 0.035);
  const SurfaceMesh result = MeshFromDepthMaps(views, SurfaceMeshOptions());
  ASSERT_GT(result.mesh.triangles.size(), 10000u);
  ASSERT_EQ(result.colors.size(), result.mesh.vertices.size());
  ASSERT_EQ(result.mesh.vertex_normals.size(), result.mesh.vertices.size());
  // The border of the surface, seen by one or two views, is the noisiest part.
  EXPECT_LT(max_height(result), 0.003);
  std::vector<double> heights, normal_z;
  Eigen::AlignedBox2f extent;
  for (std::size_t i = 0; i < result.mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& p = result.mesh.vertices[i];
    heights.push_back(std::abs(p.z()));
    normal_z.push_back(-result.mesh.vertex_normals[i].z());
    extent.extend(p.head<2>());
  }
  // Up to five views of 0.5 mm noise averaged, on 2 mm voxels.
  EXPECT_LT(ComputeErrorStats(heights).median, 0.0004);
  EXPECT_LT(ComputeErrorStats(heights).p90, 0.0012);
  EXPECT_LT(ComputeErrorStats(normal_z).median, -0.97);  // faces up, towards the cameras
  EXPECT_LT(ComputeErrorStats(normal_z).p90, -0.85);
  EXPECT_NEAR(result.colors[0].x(), 30 / 255.0, 0.01);  // RGB from the BGR image
  EXPECT_GT(extent.volume(), 0.2 * 0.2);
  // Counter-clockwise seen from outside: each triangle's normal faces up as its vertices' do.
  int up = 0;
  for (const Eigen::Vector3i& t : result.mesh.triangles) {
    const Eigen::Vector3f& a = result.mesh.vertices[t[0]];
    up += (result.mesh.vertices[t[1]] - a).cross(result.mesh.vertices[t[2]] - a).z() > 0;
  }
  EXPECT_GT(up, 0.99 * result.mesh.triangles.size());
}

TEST(MeshFromDepthMaps, CoarsensTheVoxelToStayWithinTheTriangleBudget) {
  Rng rng(testing::TestSeed());
  const std::vector<FusionView> views = PlaneViews(0.0005, rng);
  const SurfaceMesh fine = MeshFromDepthMaps(views, SurfaceMeshOptions());
  // Within the default budget: the pixels' footprint at 0.45 m (the test camera's 3.7 mm pixels).
  EXPECT_NEAR(fine.voxel_size_m, 0.0037, 0.0002);
  SurfaceMeshOptions budget;
  budget.max_triangles = static_cast<int>(fine.mesh.triangles.size() / 4);
  const SurfaceMesh coarse = MeshFromDepthMaps(views, budget);
  EXPECT_LE(coarse.mesh.triangles.size(), static_cast<std::size_t>(budget.max_triangles));
  // A quarter of the triangles needs twice the voxel; the estimate allows for rougher surfaces
  // than a plane (3.5 triangles per voxel crossed, a plane gives 2), so it is 1.3 times coarser.
  EXPECT_GT(coarse.mesh.triangles.size(), budget.max_triangles / 2);
  EXPECT_GT(coarse.voxel_size_m / fine.voxel_size_m, 2.0);
  EXPECT_LT(coarse.voxel_size_m / fine.voxel_size_m, 3.0);
  std::vector<double> heights;
  for (const Eigen::Vector3f& p : coarse.mesh.vertices) heights.push_back(std::abs(p.z()));
  EXPECT_LT(ComputeErrorStats(heights).median, 0.0004);  // the plane where it was
}

}  // namespace
}  // namespace mvf
