#include "mvf/recon/dense_reconstruction.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/depth_errors.h"
#include "mvf/eval/point_cloud_metrics.h"
#include "mvf/geometry/primitive.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/render/renderer.h"
#include "mvf/synth/synthesize.h"
#include "mvf/synth/texture.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

TEST(ReconstructDense, FusesAGeneratedTabletopIntoACloudOnTheTrueSurface) {
  testing::ScopedTempDir dir;
  SynthOptions synth;
  synth.seed = testing::TestSeed();
  synth.num_frames = 16;
  synth.supersampling = 1;
  synth.surface_spacing = 0.004;
  Synthesize(synth, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture/groundtruth.json", capture.frames.size());
  const std::vector<cv::Mat> images = ReadCaptureImages(capture);
  const std::vector<Camera> cameras = capture.Cameras();
  const std::vector<Rigid3d> kinematic = capture.WorldFromCameras();
  // The sparse points come from the refinement; the stereo runs on the true poses, so that the
  // numbers below measure it alone (pose errors are the refinement's tests).
  const PoseRefinementResult poses = RefinePoses(images, cameras, kinematic, capture.pose_accuracy, PoseRefinementOptions());
  ASSERT_EQ(poses.status, PoseRefinementResult::Status::kSuccess);
  DenseOptions options;
  options.fusion.voxel_size_m = 0.004;
  // With the free-space test (off by default for Level 2's sake:
  // docs/decisions/2026-12-22-free-space-test-off-by-default.md); without it
  // precision at 1 cm is 0.93 on this short arc.
  options.fusion.max_free_space_violations = 0;
  const DenseResult dense =
      ReconstructDense(images, cameras, truth.world_from_camera, poses.visibility,
                       DepthRangesFromSparsePoints(truth.world_from_camera, poses.visibility), options);
  ASSERT_GE(dense.depth_maps.size(), 8u);

  // Depth maps on the images' grid against the rendered truth.
  DepthMapErrors depth_errors;
  for (std::size_t k = 0; k < dense.depth_maps.size(); ++k) {
    ASSERT_EQ(dense.depth_maps[k].depth.size(), images[0].size());
    CompareDepthMaps(DepthToMillimetres(dense.depth_maps[k].depth),
                     ReadDepthImage(TrueDepthPath(dir.path() / "capture", dense.depth_maps[k].frame)), &depth_errors);
  }
  const ErrorStats depth = ComputeErrorStats(depth_errors.errors_m);
  // Both depth maps are in whole millimetres.
  EXPECT_LE(depth.median, 0.0015);
  EXPECT_LE(depth.p90, 0.004);
  // Walls beyond the depth range, textureless patches and the frames' edges get no depth.
  EXPECT_GT(depth_errors.Completeness(), 0.35);

  const PointCloud surface = ReadPointCloudPly(dir.path() / "capture" / truth.surface);
  const std::vector<FScore> f = ComputeFScores(dense.cloud, surface, {0.01}, BoundsWithMargin(surface, 0.05));
  EXPECT_GT(f[0].precision, 0.96);
  EXPECT_GT(f[0].recall, 0.55);  // 16 frames on a short arc see part of the table only
}

// Six views of a textured slab through `camera`, with the depth rendered through its lens, and
// sparse points on the slab that every frame sees.
struct SlabViews {
  std::vector<cv::Mat> images, true_depth;
  std::vector<Camera> cameras;
  std::vector<Rigid3d> poses;
  SparseVisibility sparse;
};

SlabViews RenderSlab(const Camera& camera, Rng& rng) {
  const Primitive slab = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, -0.01}), {0.8, 0.8, 0.02});
  TriangleMesh mesh = slab.ToMesh();
  cv::Mat grey;
  const cv::Mat noise = (ValueNoise(1024, 16, 1, rng) + ValueNoise(1024, 64, 1, rng) + ValueNoise(1024, 256, 1, rng)) / 3;
  noise.convertTo(grey, CV_8U, 255.0);
  cv::cvtColor(grey, mesh.materials[0].texture, cv::COLOR_GRAY2BGR);
  RenderScene scene;
  scene.AddMesh(std::move(mesh), {1, 100});
  scene.Commit();
  SlabViews views;
  for (int i = 0; i < 6; ++i) {
    const double a = 0.08 * i;
    views.poses.push_back(LookAt({0.35 * std::sin(a), -0.35 * std::cos(a), 0.4}, {0, 0, 0}, Eigen::Vector3d::UnitZ()));
    const RenderedView view = RenderView(scene, camera, views.poses.back(), RenderOptions());
    views.images.emplace_back();
    view.color.convertTo(views.images.back(), CV_8UC3, 255.0);
    views.true_depth.push_back(view.depth);
    views.cameras.push_back(camera);
  }
  for (int k = 0; k < 200; ++k) {
    views.sparse.points.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.15, 0.15), 0);
    views.sparse.frames.push_back({0, 1, 2, 3, 4, 5});
  }
  return views;
}

// The depth maps' errors against the rendered truth, on the images' own grid (which they must be on).
std::vector<double> DepthErrors(const DenseResult& dense, const SlabViews& views) {
  std::vector<double> errors;
  for (const FusedDepthMap& map : dense.depth_maps) {
    EXPECT_EQ(map.depth.size(), views.images[0].size());
    if (map.depth.size() != views.images[0].size()) continue;
    const cv::Mat& truth = views.true_depth[map.frame];
    for (int v = 0; v < map.depth.rows; ++v) {
      for (int u = 0; u < map.depth.cols; ++u) {
        const float d = map.depth.at<float>(v, u), t = truth.at<float>(v, u);
        if (d > 0 && t > 0) errors.push_back(std::abs(d - t));
      }
    }
  }
  return errors;
}

DenseResult ReconstructSlab(const SlabViews& views, const DenseOptions& options) {
  return ReconstructDense(views.images, views.cameras, views.poses, views.sparse,
                          DepthRangesFromSparsePoints(views.poses, views.sparse), options);
}

// Distorted cameras: the stereo runs on undistorted images, and its depth maps come back on the
// images' own (distorted) pixel grid, where they must match the depth rendered through the lens.
TEST(ReconstructDense, DepthMapsOfDistortedCamerasLieOnTheImageGrid) {
  Rng rng(testing::TestSeed());
  Camera camera = Camera::Pinhole(320, 240, 260);
  camera.distortion = {-0.25, 0.08, 0.001, -0.001, 0};  // strong barrel distortion
  const SlabViews views = RenderSlab(camera, rng);
  DenseOptions options;
  options.keyframes.min_baseline_m = 0;
  options.fusion.voxel_size_m = 0;
  const DenseResult dense = ReconstructSlab(views, options);
  ASSERT_EQ(dense.depth_maps.size(), 6u);
  EXPECT_EQ(dense.image_halvings, 0);
  const std::vector<double> errors = DepthErrors(dense, views);
  EXPECT_GT(errors.size(), 6 * 320 * 240 / 2);
  // Without the undistortion (or with the depth maps left on the pinhole grid) the error at the
  // image edges would be centimetres.
  EXPECT_LT(ComputeErrorStats(errors).median, 0.001);
  EXPECT_LT(ComputeErrorStats(errors).p90, 0.003);
}

// Pixels four times finer than the fusion's voxel: the stereo runs on images halved once, and the
// depth maps still come back on the images' full-size, distorted grid.
TEST(ReconstructDense, HalvesImagesFinerThanTheFusionKeeps) {
  Rng rng(testing::TestSeed());
  Camera camera = Camera::Pinhole(640, 480, 520);  // 1 mm pixels at the slab
  camera.distortion = {-0.25, 0.08, 0.001, -0.001, 0};
  const SlabViews views = RenderSlab(camera, rng);
  DenseOptions options;
  options.keyframes.min_baseline_m = 0;
  options.fusion.voxel_size_m = 0.004;
  const DenseResult dense = ReconstructSlab(views, options);
  ASSERT_EQ(dense.depth_maps.size(), 6u);
  EXPECT_EQ(dense.image_halvings, 1);  // 4 pixels to a voxel, 2 once halved, 1 (< 1.5) twice
  const std::vector<double> errors = DepthErrors(dense, views);
  EXPECT_GT(errors.size(), 6 * 640 * 480 / 2);
  EXPECT_LT(ComputeErrorStats(errors).median, 0.001);
  EXPECT_LT(ComputeErrorStats(errors).p90, 0.003);
  options.min_pixels_per_voxel = 0;
  EXPECT_EQ(ReconstructSlab(views, options).image_halvings, 0);
}

}  // namespace
}  // namespace mvf
