// index.html in headless Chromium (Debian's `chromium`, installed by scripts/setup, drawing WebGL
// with SwiftShader): the page loads without errors and its screenshot shows the scene. And
// report.html's content.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mvf/report/evaluation.h"
#include "mvf/report/report.h"
#include "mvf/report/viewer.h"
#include "mvf/util/testing.h"
#include "mvf/util/text_table.h"

namespace mvf {
namespace {

// A square of n x n cells of `cell` metres at z = 0, two triangles per cell.
TriangleMesh GridMesh(int n, float cell) {
  TriangleMesh mesh;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) mesh.vertices.emplace_back(cell * (i - n / 2), cell * (j - n / 2), 0.0f);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + n + 1;
      mesh.triangles.emplace_back(a, b, a + 1);
      mesh.triangles.emplace_back(a + 1, b, b + 1);
    }
  }
  return mesh;
}

// A red table of points, an orange box (a cuboid primitive) on it, a camera path above, a blue
// surface mesh under the points and the box's best grasp (their layers off at first).
ViewerContent MakeContent() {
  ViewerContent content;
  content.title = "test <scene>";
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      content.cloud.points.emplace_back(0.005f * i, 0.005f * j, 0.0f);
      content.cloud.colors.emplace_back(0.9f, 0.1f, 0.1f);
    }
  }
  SceneModel model;
  model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, 0.05}), {0.06, 0.08, 0.1}), 0.9, 5, ""});
  for (int k = 0; k < 8; ++k) {
    const double angle = 0.4 * k;
    const Eigen::Vector3d centre(0.4 * std::cos(angle), 0.4 * std::sin(angle), 0.4);
    model.frames.push_back({"", Rigid3d(Eigen::Quaterniond::Identity(), centre), std::nullopt, "", {}});
  }
  const CloudLabels labels{std::vector<PointLabel>(content.cloud.points.size(), PointLabel::kTable),
                           std::vector<int>(content.cloud.points.size(), -1)};
  ViewerContent scene = SceneViewerContent(content.title, model, content.cloud, {}, &labels);
  AddTruthSolids({Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.12, 0, 0.05}), 0.03, 0.1)}, &scene);
  model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  AddGrasps(PlanGrasps(model, {}, {}, Eigen::Vector3d::UnitZ(), GraspOptions{}), &scene);
  scene.surface = GridMesh(40, 0.005);
  scene.surface_colors.assign(scene.surface.vertices.size(), Eigen::Vector3f(0.1f, 0.2f, 0.9f));
  return scene;
}

constexpr const char* kSwiftShader = "--use-angle=swiftshader --enable-unsafe-swiftshader";

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs headless Chromium on `page`, drawing WebGL with SwiftShader; returns its exit status.
int Chromium(const std::filesystem::path& profile, const std::string& arguments, const std::filesystem::path& page) {
  return std::system(testing::ChromiumCommand(page, kSwiftShader + std::string(" ") + arguments, profile).c_str());
}

TEST(ViewerPage, LoadsInChromiumAndShowsTheScene) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null"), 0) << "chromium not found: run scripts/setup";
  testing::ScopedTempDir dir;
  WriteViewerPage(dir.path() / "index.html", MakeContent());
  // The page reports its state in #mvf-status: "ready: ..." after drawing, "error: ..." on any error.
  const std::string dom = testing::ChromiumDom(dir.path() / "index.html", kSwiftShader + std::string(" --virtual-time-budget=5000"),
                                               "<div id=\"mvf-status\">loading");
  EXPECT_EQ(testing::DivText(dom, "mvf-status"), "ready: 6561 points, 3 meshes, 8 cameras");
  EXPECT_NE(dom.find("<b id=\"mvf-title\">test &lt;scene&gt;</b>"), std::string::npos);  // the title, as text
  EXPECT_NE(dom.find("id=\"toggle-labels\""), std::string::npos);  // colour by label, offered as the cloud has labels
  EXPECT_NE(dom.find("id=\"toggle-surface\""), std::string::npos);  // the surface mesh's layer
  EXPECT_NE(dom.find("id=\"toggle-grasps\""), std::string::npos);   // the grasps' layer

  ASSERT_EQ(Chromium(dir.path() / "profile", "--window-size=640,480 --screenshot=" + (dir.path() / "shot.png").string(),
                     dir.path() / "index.html"),
            0);
  const cv::Mat shot = cv::imread((dir.path() / "shot.png").string(), cv::IMREAD_COLOR);
  if (const char* keep = std::getenv("MVF_KEEP_SCREENSHOT")) cv::imwrite(keep, shot);
  ASSERT_EQ(shot.cols, 640);
  ASSERT_EQ(shot.rows, 480);
  // Red cloud and orange box pixels, outside the toggle panel (top left): a drawn scene, not a blank canvas.
  int red = 0, orange = 0;
  for (int v = 0; v < shot.rows; ++v) {
    for (int u = 0; u < shot.cols; ++u) {
      if (u < 320 && v < 140) continue;
      const cv::Vec3b bgr = shot.at<cv::Vec3b>(v, u);
      const int r = bgr[2], g = bgr[1], b = bgr[0];
      red += r > g + 60 && std::abs(g - b) < 40;
      orange += r > b + 60 && g > b + 20 && g < r - 15;
    }
  }
  EXPECT_GT(red, 3000);
  EXPECT_GT(orange, 5000);

  // index.html#labels: the cloud in its label colours (the table grey), no red left.
  ASSERT_EQ(Chromium(dir.path() / "profile", "--window-size=640,480 --screenshot=" + (dir.path() / "labels.png").string(),
                     dir.path() / "index.html#labels"),
            0);
  const cv::Mat labelled = cv::imread((dir.path() / "labels.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(labelled.empty());
  int still_red = 0;
  for (int v = 140; v < labelled.rows; ++v) {
    for (int u = 0; u < labelled.cols; ++u) {
      const cv::Vec3b bgr = labelled.at<cv::Vec3b>(v, u);
      still_red += bgr[2] > bgr[1] + 60 && std::abs(bgr[1] - bgr[0]) < 40;
    }
  }
  EXPECT_LT(still_red, red / 20);
}

TEST(ViewerPage, SimplifiesALargeSurfaceMeshToTheCap) {
  testing::ScopedTempDir dir;
  ViewerContent content;
  content.surface = GridMesh(300, 0.002);  // 180k triangles
  ViewerOptions options;
  options.max_surface_triangles = 20000;
  WriteViewerPage(dir.path() / "index.html", content, options);
  const std::string page = ReadText(dir.path() / "index.html");
  const std::string key = "\"triangles\":";
  const std::size_t at = page.find(key);
  ASSERT_NE(at, std::string::npos);
  const long triangles = std::stol(page.substr(at + key.size()));
  EXPECT_LE(triangles, 20000);
  EXPECT_GT(triangles, 5000);
}

TEST(ReportPage, HasTheTablesCurvesAndPictures) {
  testing::ScopedTempDir dir;
  const ViewerContent content = MakeContent();
  SceneModel model;
  model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, 0.05}), {0.06, 0.08, 0.1}), 0.9, 5, ""});
  model.levels = {1, 2};
  model.stages = {"pose_refinement", "stereo"};
  model.timings_s = {{"validate", 0.5}, {"pose_refinement", 3.0}, {"stereo", 1.5}};
  model.pose_accuracy = ScenePoseAccuracy{{0.3, 0.003}, "estimated", PoseAccuracy{0.3, 0.003},
                                          ScenePlacement{{0.35, 0.0045}, 0.93, 2.1, PoseAccuracy{0.6, 0.007}, "no better & worse"}};
  model.frames.push_back({"images/000000.png", Rigid3d(), std::nullopt, "",
                          {true, false, "", FrameRegistration::Correction{0.2, 0.002, 1.5}, "", PoseAccuracy{0.35, 0.0045}}});
  model.frames.push_back({"images/000001.png", Rigid3d(), std::nullopt, "",
                          {false, false, "the same image as frame 0 (< 1 grey level)", std::nullopt, "", std::nullopt}});
  cv::Mat mask(30, 40, CV_8U, cv::Scalar(255));
  mask(cv::Rect(0, 20, 10, 10)).setTo(0);  // 100 of 1200 pixels
  cv::imwrite((dir.path() / "camera_mask.png").string(), mask);
  model.camera_mask = "camera_mask.png";
  SceneEvaluation evaluation;
  evaluation.primitives.emplace();
  PrimitiveMetrics& primitives = evaluation.primitives->metrics;
  primitives.num_truth = 2;
  primitives.num_detected = 1;
  // The errors of two true primitives: 10 mm and a miss.
  primitives.add_s = ComputeAccuracyCurve({0.01, std::numeric_limits<double>::infinity()});
  evaluation.detection_rates = DetectionRates{};
  DetectionRates& rates = *evaluation.detection_rates;
  rates.num_objects = 2;
  rates.primitives_detected = rates.integrated_detected = 1;
  rates.primitives_rate = rates.integrated_rate = 0.5;
  model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  const GraspPlan grasps = PlanGrasps(model, {}, {}, Eigen::Vector3d::UnitZ(), GraspOptions{});
  WriteReportPage(dir.path() / "report.html", "my scene", model, content.cloud, {}, &evaluation, {}, &grasps);
  const std::string page = ReadText(dir.path() / "report.html");
  EXPECT_NE(page.find("<td>pose_refinement</td><td>3.00</td><td>60.0</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>total</td><td>5.00</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>integrated scene</td><td>1 / 2</td><td>0.500</td>"), std::string::npos);
  // The grasps: the box's ten best (across its 6 cm).
  EXPECT_NE(page.find("<td>primitive_000</td><td>primitive</td><td>10</td>"), std::string::npos);
  EXPECT_NE(page.find("10 grasps for 1 of 1 objects"), std::string::npos);
  // Level 1's priors and the frame it left out, with why.
  EXPECT_NE(page.find("<td>0.300 deg / 3.00 mm (estimated)</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>frames registered</td><td>1 of 2</td>"), std::string::npos);
  EXPECT_NE(page.find("<td>0.350 deg / 4.50 mm; arm errors correlated 0.93 from frame to frame, worth 2.1 independent "
                      "frames; hand-eye offset to 0.600 deg / 7.00 mm</td>"),
            std::string::npos);
  EXPECT_NE(page.find("<td>placement weak</td><td>no better &amp; worse</td>"), std::string::npos);
  // Escaped once (the table escapes its cells; they were escaped twice).
  EXPECT_NE(page.find("<td>images/000001.png</td><td>left out</td><td>the same image as frame 0 (&lt; 1 grey level)</td>"),
            std::string::npos);
  // The corrections along the sequence (one dot, one frame left out) and the camera mask.
  EXPECT_NE(page.find("<circle cx=\"40\" cy=\"83\""), std::string::npos);  // 1.5 of 3 sigmas over 146 px
  EXPECT_NE(page.find("fill=\"#d62728\""), std::string::npos);
  EXPECT_NE(page.find("<td>rigid to the camera (masked)</td><td>8.3% of the image</td>"), std::string::npos);
  // The ADD-S curve: (0, 0) then 60 points, x over 0-100 mm; half the objects are within 10 mm.
  EXPECT_NE(page.find("<polyline"), std::string::npos);
  EXPECT_NE(page.find("AUC " + FormatFixed(primitives.add_s.auc, 3)), std::string::npos);
  EXPECT_NEAR(primitives.add_s.auc, 0.45, 0.01);
  // Three pictures (the cloud; the primitive over it; the camera mask), inline PNGs.
  std::size_t pictures = 0;
  for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
       at = page.find("data:image/png;base64,", at + 1)) {
    ++pictures;
  }
  EXPECT_EQ(pictures, 3u);
}

}  // namespace
}  // namespace mvf
