#include "mvf/recon/plane_sweep.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mvf/eval/camera_errors.h"
#include "mvf/geometry/primitive.h"
#include "mvf/render/renderer.h"
#include "mvf/synth/texture.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

Camera TestCamera() {
  return Camera::Pinhole(320, 240, 300);
}

// Random grey texture with as much detail at 1/256 of its side as at 1/16 and 1/64.
cv::Mat NoiseTexture(int size, Rng& rng) {
  cv::Mat grey, bgr;
  const cv::Mat noise = (ValueNoise(size, 16, 1, rng) + ValueNoise(size, 64, 1, rng) + ValueNoise(size, 256, 1, rng)) / 3;
  noise.convertTo(grey, CV_8U, 255.0);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// A textured slab (its top at z = 0) with an optional textured box on it, seen by a reference
// camera and four source cameras 4-8 degrees around it, all looking at the slab's centre.
struct StereoScene {
  explicit StereoScene(bool with_box) {
    Rng rng(testing::TestSeed());
    floor = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, -0.01}), {0.6, 0.6, 0.02});
    TriangleMesh floor_mesh = floor.ToMesh();
    floor_mesh.materials[0].texture = NoiseTexture(1024, rng);
    scene.AddMesh(std::move(floor_mesh), {1, 100});
    if (with_box) {
      box = Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())),
                                      {0.02, -0.01, 0.04}), {0.08, 0.12, 0.08});
      TriangleMesh box_mesh = box->ToMesh();
      box_mesh.materials[0].texture = NoiseTexture(512, rng);
      scene.AddMesh(std::move(box_mesh), {2, 2});
    }
    scene.Commit();
    const Eigen::Vector3d target(0, 0, 0.02);
    const std::vector<Eigen::Vector3d> centres = {{0.25, -0.35, 0.40}, {0.29, -0.32, 0.41}, {0.21, -0.38, 0.39},
                                                  {0.26, -0.33, 0.45}, {0.24, -0.37, 0.35}};
    RenderOptions render;
    render.supersampling = 2;
    for (const Eigen::Vector3d& centre : centres) {
      const Rigid3d pose = LookAt(centre, target, Eigen::Vector3d::UnitZ());
      const RenderedView view = RenderView(scene, camera, pose, render);
      cv::Mat bgr;
      view.color.convertTo(bgr, CV_8UC3, 255.0);
      views.push_back(MakeStereoView(bgr, camera, pose, 3));
      true_depth.push_back(view.depth);
      instances.push_back(view.instance);
    }
  }

  // Depth errors (metres) of the reference view's estimate on pixels of `instance`, and the
  // share of those pixels that got a depth.
  std::pair<ErrorStats, double> Errors(const DepthMap& estimate, int instance) const {
    std::vector<double> errors;
    int pixels = 0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        if (instances[0].at<std::uint16_t>(v, u) != instance) continue;
        ++pixels;
        const float d = estimate.depth.at<float>(v, u);
        if (d > 0) errors.push_back(std::abs(d - true_depth[0].at<float>(v, u)));
      }
    }
    return {ComputeErrorStats(errors), static_cast<double>(errors.size()) / std::max(1, pixels)};
  }

  Camera camera = TestCamera();
  Primitive floor;
  std::optional<Primitive> box;
  RenderScene scene;
  std::vector<StereoView> views;
  std::vector<cv::Mat> true_depth, instances;
};

DepthMap Estimate(const StereoScene& scene, const PlaneSweepOptions& options = PlaneSweepOptions(),
                  const std::optional<Eigen::Vector4d>& table_plane = std::nullopt) {
  std::vector<const StereoView*> sources;
  for (std::size_t i = 1; i < scene.views.size(); ++i) sources.push_back(&scene.views[i]);
  return EstimateDepthMap(scene.views[0], sources, 0.35, 0.7, options, table_plane);
}

TEST(EstimateDepthMap, RecoversASlantedTexturedPlane) {
  const StereoScene scene(/*with_box=*/false);
  const auto [errors, coverage] = scene.Errors(Estimate(scene), 1);
  // The plane is seen at about 50 degrees from its normal; the cascade's last stage steps about
  // 2 mm in depth here, refined by the parabola.
  EXPECT_LT(errors.median, 0.0008);
  EXPECT_LT(errors.p90, 0.002);
  EXPECT_GT(coverage, 0.9);
}

TEST(EstimateDepthMap, RecoversABoxOnThePlaneWithSharpEdges) {
  const StereoScene scene(/*with_box=*/true);
  const DepthMap estimate = Estimate(scene);
  const auto [box_errors, box_coverage] = scene.Errors(estimate, 2);
  const auto [floor_errors, floor_coverage] = scene.Errors(estimate, 1);
  // The box's sides are seen at grazing angles and in shadow: low contrast, broad cost curves,
  // and the uniqueness test leaves much of them without depth.
  EXPECT_LT(box_errors.median, 0.002);
  EXPECT_LT(box_errors.p90, 0.008);
  EXPECT_GT(box_coverage, 0.4);
  // Occlusions next to the box: the best two of four views still see the floor there.
  EXPECT_LT(floor_errors.median, 0.001);
  EXPECT_LT(floor_errors.p90, 0.004);
  EXPECT_GT(floor_coverage, 0.85);
}

TEST(EstimateDepthMap, TriesTheTablePlaneEverywhereWithoutPaintingItOverTheBox) {
  const StereoScene scene(/*with_box=*/true);
  const auto [floor_before, floor_coverage_before] = scene.Errors(Estimate(scene), 1);
  const DepthMap with_table = Estimate(scene, PlaneSweepOptions(), Eigen::Vector4d(0, 0, 1, 0));
  const auto [floor_errors, floor_coverage] = scene.Errors(with_table, 1);
  const auto [box_errors, box_coverage] = scene.Errors(with_table, 2);
  // The plane's windows are warped exactly: the floor gains depth and accuracy (its depth is the
  // plane's, without the sweep's 2 mm steps) ...
  EXPECT_GT(floor_coverage, floor_coverage_before + 0.005);
  EXPECT_LT(floor_errors.median, 0.5 * floor_before.median);
  EXPECT_LT(floor_errors.p90, 0.5 * floor_before.p90);
  // ... and the box's pixels, which the sweep finds in front of the plane, keep their own depths.
  EXPECT_LT(box_errors.median, 0.002);
  EXPECT_LT(box_errors.p90, 0.0075);
  EXPECT_GT(box_coverage, 0.8);
  // A plane 2 cm off the floor matches nothing: the floor keeps the sweep's depths.
  const auto [off_errors, off_coverage] = scene.Errors(Estimate(scene, PlaneSweepOptions(), Eigen::Vector4d(0, 0, 1, -0.02)), 1);
  EXPECT_LT(off_errors.median, 0.001);
  EXPECT_LT(off_errors.p90, 0.004);
  EXPECT_GT(off_coverage, 0.85);
}

TEST(EstimateDepthMap, LeavesTexturelessSurfacesWithoutDepth) {
  StereoScene scene(/*with_box=*/false);
  for (StereoView& view : scene.views) {
    for (cv::Mat& level : view.gray) level.setTo(0.5f);
  }
  const auto [errors, coverage] = scene.Errors(Estimate(scene), 1);
  EXPECT_EQ(coverage, 0.0);
}

// The first pass of view `reference` of the scene, the other four views its sources.
DepthMap EstimateView(const StereoScene& scene, std::size_t reference) {
  std::vector<const StereoView*> sources;
  for (std::size_t i = 0; i < scene.views.size(); ++i) {
    if (i != reference) sources.push_back(&scene.views[i]);
  }
  return EstimateDepthMap(scene.views[reference], sources, 0.35, 0.7, PlaneSweepOptions());
}

TEST(RefineDepthMapGeometric, MovesTheDepthsTowardsTheNeighbours) {
  const StereoScene scene(/*with_box=*/true);
  const DepthMap first = EstimateView(scene, 0);
  std::vector<const StereoView*> sources;
  for (std::size_t i = 1; i < scene.views.size(); ++i) sources.push_back(&scene.views[i]);
  auto refine = [&](const std::vector<cv::Mat>& neighbour_depths, const PlaneSweepOptions& options) {
    std::vector<DepthNeighbour> neighbours;
    for (std::size_t i = 0; i < neighbour_depths.size(); ++i) {
      neighbours.push_back({&scene.views[i + 1], &neighbour_depths[i]});
    }
    return RefineDepthMapGeometric(scene.views[0], sources, first.depth, neighbours, 0.35, 0.7, options);
  };
  PlaneSweepOptions keeps, drops;
  keeps.geometric_drops_outliers = false;
  drops.geometric_drops_outliers = true;
  // Without neighbours: the first pass unchanged.
  const DepthMap alone = refine({}, keeps);
  EXPECT_EQ(cv::countNonZero(alone.depth != first.depth), 0);
  // With the neighbours' own first passes no pixel gains a depth, and the errors shrink. Keeping
  // every first-pass pixel: floor median 0.50 -> 0.35 mm, p90 1.8 -> 1.5 mm; box 1.5 -> 0.97 mm,
  // p90 5.9 -> 5.6 mm. Dropping those whose neighbours put them beyond the pass's +-2 steps: the
  // box's p90 3.8 mm, for a tenth of its pixels.
  std::vector<cv::Mat> estimated;
  for (std::size_t i = 1; i < scene.views.size(); ++i) estimated.push_back(EstimateView(scene, i).depth);
  for (const PlaneSweepOptions& options : {keeps, drops}) {
    const bool dropping = options.geometric_drops_outliers;
    const DepthMap refined = refine(estimated, options);
    EXPECT_EQ(cv::countNonZero((refined.depth > 0) & (first.depth == 0)), 0);
    if (!dropping) {
      EXPECT_EQ(cv::countNonZero((refined.depth == 0) & (first.depth > 0)), 0);
    }
    for (int instance : {1, 2}) {
      const auto [before, coverage_before] = scene.Errors(first, instance);
      const auto [after, coverage_after] = scene.Errors(refined, instance);
      EXPECT_LT(after.median, 0.8 * before.median) << dropping << " " << instance;
      EXPECT_LT(after.p90, (dropping ? 0.85 : 1.0) * before.p90) << dropping << " " << instance;
      EXPECT_GT(coverage_after, 0.85 * coverage_before) << dropping << " " << instance;
    }
  }
  // With the true depths as the neighbours': the box's median error at most half the first
  // pass's (0.42 mm keeping, 0.33 mm dropping), and dropping its p90 too (1.9 mm).
  std::vector<cv::Mat> truth(scene.true_depth.begin() + 1, scene.true_depth.end());
  const ErrorStats box_before = scene.Errors(first, 2).first;
  EXPECT_LT(scene.Errors(refine(truth, keeps), 2).first.median, 0.5 * box_before.median);
  const ErrorStats box_true = scene.Errors(refine(truth, drops), 2).first;
  EXPECT_LT(box_true.median, 0.5 * box_before.median);
  EXPECT_LT(box_true.p90, 0.5 * box_before.p90);
  // With the table plane given to both passes, still no pixel gains a depth (not even the
  // plane's, which the first pass refused in front of the box).
  const Eigen::Vector4d table(0, 0, 1, 0);
  std::vector<DepthNeighbour> neighbours;
  for (std::size_t i = 0; i < estimated.size(); ++i) neighbours.push_back({&scene.views[i + 1], &estimated[i]});
  const DepthMap first_with_table = Estimate(scene, PlaneSweepOptions(), table);
  const DepthMap refined_with_table = RefineDepthMapGeometric(scene.views[0], sources, first_with_table.depth,
                                                              neighbours, 0.35, 0.7, PlaneSweepOptions(), table);
  EXPECT_EQ(cv::countNonZero((refined_with_table.depth > 0) & (first_with_table.depth == 0)), 0);
  EXPECT_GT(scene.Errors(refined_with_table, 2).second, 0.7);
}

TEST(PlaneSweepOptions, RejectsBadValues) {
  PlaneSweepOptions options;
  options.interval_ratios = {4, 2};
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "interval_ratios = [4, 2]: must have one ratio per stage of num_hypotheses");
  options = PlaneSweepOptions();
  options.num_best_views = 0;
  EXPECT_FALSE(options.Check(&why));
}

}  // namespace
}  // namespace mvf
