#include "mvf/recon/dense_reconstruction.h"

#include <gtest/gtest.h>

#include "mvf/eval/camera_errors.h"
#include "mvf/eval/depth_errors.h"
#include "mvf/eval/point_cloud_metrics.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/recon/pose_refinement.h"
#include "mvf/synth/synthesize.h"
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
  std::vector<Camera> cameras;
  std::vector<Rigid3d> kinematic;
  for (const CaptureFrame& frame : capture.frames) {
    cameras.push_back(frame.camera);
    kinematic.push_back(frame.world_from_camera);
  }
  // The sparse points come from the refinement; the stereo runs on the true poses, so that the
  // numbers below measure it alone (pose errors are the refinement's tests).
  const PoseRefinementResult poses = RefinePoses(images, cameras, kinematic, PoseRefinementOptions());
  ASSERT_EQ(poses.status, PoseRefinementResult::Status::kSuccess);
  DenseOptions options;
  options.fusion.voxel_size_m = 0.004;
  const DenseResult dense =
      ReconstructDense(images, cameras, truth.world_from_camera, poses.visibility,
                       DepthRangesFromSparsePoints(truth.world_from_camera, poses.visibility), options);
  ASSERT_GE(dense.reference_frames.size(), 8u);
  ASSERT_EQ(dense.depth_maps.size(), dense.reference_frames.size());

  // Depth maps on the images' grid against the rendered truth.
  DepthMapErrors depth_errors;
  for (std::size_t k = 0; k < dense.reference_frames.size(); ++k) {
    ASSERT_EQ(dense.depth_maps[k].size(), images[0].size());
    char name[64];
    std::snprintf(name, sizeof(name), "capture/truth/depth/%06d.png", dense.reference_frames[k]);
    cv::Mat millimetres;
    dense.depth_maps[k].convertTo(millimetres, CV_16U, 1000.0);
    CompareDepthMaps(millimetres, ReadDepthImage(dir.path() / name), &depth_errors);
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

}  // namespace
}  // namespace mvf
