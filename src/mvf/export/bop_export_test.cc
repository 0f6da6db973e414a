// The BOP export read back by an independent reader: Python's json and csv modules recompute each
// object's world pose from scene_camera.json and scene_gt.json (or the results CSV) and compare it
// with the generator's ground truth.
#include "mvf/export/bop_export.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

// Prints {"gt": [[im_id, obj_id, world_from_object 4x4], ...], "results": [...]} for a BOP scene.
constexpr const char* kReader = R"PY(
import csv, json, sys
scene, csv_path = sys.argv[1], sys.argv[2]
cams = json.load(open(scene + "/scene_camera.json"))
def world_from(cam, r_m2c, t_m2c):
    R = [cam["cam_R_w2c"][3 * i:3 * i + 3] for i in range(3)]
    t = [v / 1000.0 for v in cam["cam_t_w2c"]]
    Rm = [r_m2c[3 * i:3 * i + 3] for i in range(3)]
    tm = [v / 1000.0 for v in t_m2c]
    # world_from_object = inverse(w2c) * m2c
    Rt = [[R[j][i] for j in range(3)] for i in range(3)]
    Rw = [[sum(Rt[i][k] * Rm[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    tw = [sum(Rt[i][k] * (tm[k] - t[k]) for k in range(3)) for i in range(3)]
    return [Rw[0] + [tw[0]], Rw[1] + [tw[1]], Rw[2] + [tw[2]], [0, 0, 0, 1]]
gt = []
for im, objects in json.load(open(scene + "/scene_gt.json")).items():
    for o in objects:
        gt.append([int(im), o["obj_id"], world_from(cams[im], o["cam_R_m2c"], o["cam_t_m2c"])])
results = []
for row in csv.DictReader(open(csv_path)):
    r = [float(v) for v in row["R"].split()]
    t = [float(v) for v in row["t"].split()]
    results.append([int(row["im_id"]), int(row["obj_id"]), world_from(cams[row["im_id"]], r, t), int(row["scene_id"]), float(row["time"])])
print(json.dumps({"gt": gt, "results": results}))
)PY";

Rigid3d FromJson(const nlohmann::json& rows) {
  return JsonFields("reader").Rigid(rows, "world_from_object");
}

TEST(BopExport, ThePosesComeBackThroughTheBopFiles) {
  testing::ScopedTempDir dir;
  Synthesize(SmallTestCaptureOptions(3, 1), dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture" / "groundtruth.json", capture.frames.size());
  ASSERT_EQ(truth.objects.size(), 2u);  // a box and a can

  const fs::path dataset = dir.path() / "bop";
  const BopSceneExportSummary summary = ExportBopScene(capture, LoadObjectModels(capture), truth.world_from_camera, &truth, 7, dataset);
  EXPECT_EQ(summary.images, 3u);
  EXPECT_EQ(summary.models, 2u);
  EXPECT_GT(summary.ground_truth_poses, 0u);
  const nlohmann::json info = ReadJsonFile(dataset / "models" / "models_info.json");
  EXPECT_TRUE(info["2"].contains("symmetries_continuous"));  // the can
  EXPECT_GT(info["1"]["diameter"].get<double>(), 50);        // mm
  EXPECT_TRUE(fs::is_regular_file(dataset / "models" / "obj_000001.ply"));
  EXPECT_TRUE(fs::is_regular_file(dataset / "test" / "000007" / "rgb" / "000002.png"));

  // Results: the scene model's objects at the true poses, seen from the true cameras.
  SceneModel model;
  for (std::size_t i = 0; i < capture.frames.size(); ++i) model.frames.push_back({capture.frames[i].image, truth.world_from_camera[i], {}, "", {}});
  for (const GroundTruthObject& object : truth.objects) model.objects.push_back({object.name, object.world_from_object, 0.9, 3});
  model.timings_s = {{"detection", 1.5}, {"pose_fusion", 0.3}};
  const std::size_t rows = WriteBopResults(dataset / "results.csv", capture, model, 7);
  EXPECT_EQ(rows, summary.ground_truth_poses);

  const fs::path reader = dir.path() / "read_bop.py";
  WriteFileAtomically(reader, kReader);
  const nlohmann::json read = nlohmann::json::parse(testing::CommandOutput("/usr/bin/python3 " + reader.string() + " " +
                                                           (dataset / "test" / "000007").string() + " " + (dataset / "results.csv").string()));
  ASSERT_EQ(read["gt"].size(), summary.ground_truth_poses);
  ASSERT_EQ(read["results"].size(), rows);
  for (const char* part : {"gt", "results"}) {
    for (const nlohmann::json& entry : read[part]) {
      const int obj_id = entry[1];
      const Rigid3d& expected = truth.objects[obj_id - 1].world_from_object;
      const Rigid3d pose = FromJson(entry[2]);
      EXPECT_LT((pose.translation - expected.translation).norm(), 1e-9) << part << " obj " << obj_id;
      EXPECT_LT(pose.rotation.angularDistance(expected.rotation), 1e-9) << part << " obj " << obj_id;
    }
  }
  EXPECT_EQ(read["results"][0][3], 7);
  EXPECT_NEAR(read["results"][0][4].get<double>(), 0.6, 1e-12);  // 1.8 s of Level 3 over 3 frames
}

// BOP's cameras are pinholes: a distorted capture's images are written undistorted onto their
// own cam_K (OpenCV's undistortion, the reference here), so that cam_K describes them.
TEST(BopExport, UndistortsTheImagesOfACameraWithDistortion) {
  testing::ScopedTempDir dir;
  SynthOptions options = SmallTestCaptureOptions(2, 1);
  options.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  Synthesize(options, dir.path() / "capture", false);
  const Capture capture = ReadCapture(dir.path() / "capture");
  ASSERT_TRUE(capture.frames[0].camera.HasDistortion());
  const GroundTruth truth = ReadGroundTruth(dir.path() / "capture" / "groundtruth.json", capture.frames.size());
  const fs::path dataset = dir.path() / "bop";
  const BopSceneExportSummary summary = ExportBopScene(capture, LoadObjectModels(capture), truth.world_from_camera, &truth, 1, dataset);
  EXPECT_EQ(summary.images, 2u);
  EXPECT_EQ(summary.undistorted, 2u);
  const Camera& camera = capture.frames[1].camera;
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat expected;
  cv::undistort(ReadColorImage(capture.ImagePath(1)), expected, k,
                std::vector<double>(camera.distortion.begin(), camera.distortion.end()), k);
  const cv::Mat written = ReadColorImage(dataset / "test" / "000001" / "rgb" / ("000001" + capture.ImagePath(1).extension().string()));
  ASSERT_EQ(written.size(), expected.size());
  EXPECT_EQ(cv::norm(written, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(written, ReadColorImage(capture.ImagePath(1)), cv::NORM_L1), 0.0);  // not a copy
  const nlohmann::json cameras = ReadJsonFile(dataset / "test" / "000001" / "scene_camera.json");
  EXPECT_EQ(cameras["1"]["cam_K"], nlohmann::json({camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0}));
}

}  // namespace
}  // namespace mvf
