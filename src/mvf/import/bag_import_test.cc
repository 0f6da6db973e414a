// The bag importers against bags written by independent writers: python3-rosbag (ROS 1), and
// @mcap/core with @foxglove/rosmsg2-serialization, or the sqlite3 command line (ROS 2), from the
// message list testdata/capture_to_recipe.py makes of a generated capture (a TF chain of world,
// arm base, wrist and optical frame, TF sampled around each image, a camera clock 50 ms behind).
#include "mvf/import/bag_import.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/image_io.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

const fs::path kTestdata = MVF_IMPORT_TESTDATA;
const fs::path kWriters = MVF_IMPORT_WRITERS;  // write_ros2_bag.mjs beside its node_modules

void RunCommand(const std::string& command) { ASSERT_EQ(std::system(command.c_str()), 0) << command; }

// The options of every import here: the camera clock is 50 ms behind TF's.
BagImportOptions Options() {
  BagImportOptions options;
  options.time_offset_s = 0.05;
  return options;
}

class BagImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScopedTempDir;
    SynthOptions options = SmallTestCaptureOptions(5, 2);
    options.seed = 5;
    Synthesize(options, Path("capture"), false);
    // A lens distortion for CameraInfo to carry (the images need not show it).
    nlohmann::json scene = nlohmann::json::parse(ReadFileToString(Path("capture/scene.json")));
    scene["camera"]["distortion"] = {0.1, -0.05, 0.001, -0.002, 0.01};
    WriteJsonAtomically(Path("capture/scene.json"), scene);
    original_ = new Capture(ReadCapture(Path("capture")));
    fs::create_directories(Path("raw"));
    for (std::size_t i = 0; i < original_->frames.size(); ++i) {
      cv::Mat rgb;
      cv::cvtColor(ReadColorImage(original_->ImagePath(i)), rgb, cv::COLOR_BGR2RGB);
      char name[32];
      std::snprintf(name, sizeof(name), "%06zu.rgb", i);
      WriteFileAtomically(Path("raw") / name, {reinterpret_cast<const char*>(rgb.data), rgb.total() * 3});
    }
    const std::string recipe = "/usr/bin/python3 " + (kTestdata / "capture_to_recipe.py").string() + " " + Path("capture").string();
    RunCommand(recipe + " " + Path("compressed.json").string());
    RunCommand(recipe + " " + Path("raw.json").string() + " --raw-dir " + Path("raw").string());
  }
  static void TearDownTestSuite() {
    delete original_;
    delete dir_;
  }
  static fs::path Path(const std::string& name) { return dir_->path() / name; }
  // The recipe's gravity direction in the world frame (capture_to_recipe.py).
  static Eigen::Vector3d Gravity() {
    const nlohmann::json g = nlohmann::json::parse(ReadFileToString(Path("compressed.json")))["gravity"];
    return Eigen::Vector3d(g[0], g[1], g[2]);
  }

  static fs::path WriteRos1(const std::string& recipe, const std::string& compression) {
    const fs::path bag = Path(recipe + "_" + compression + ".bag");
    if (!fs::exists(bag)) {
      RunCommand("/usr/bin/python3 " + (kTestdata / "write_ros1_bag.py").string() + " " + Path(recipe + ".json").string() + " " +
          bag.string() + " --compression " + compression);
    }
    return bag;
  }
  // `bag_compression` "file" or "message": a bag folder compressed as rosbag2's zstd compressor does.
  static fs::path WriteRos2(const std::string& recipe, const std::string& storage, const std::string& compression, bool folder,
                            const std::string& bag_compression = "") {
    const fs::path bag = Path(recipe + "_" + storage + "_" + compression + bag_compression +
                              (folder ? "_folder" : storage == "mcap" ? ".mcap" : ".db3"));
    if (!fs::exists(bag)) {
      RunCommand("node " + (kWriters / "write_ros2_bag.mjs").string() + " " + Path(recipe + ".json").string() + " " + bag.string() +
                 " --storage " + storage + " --compression " + compression + (folder ? " --folder" : "") +
                 (bag_compression.empty() ? "" : " --bag-compression " + bag_compression));
    }
    return bag;
  }

  // Imports `bag` and checks it against the original capture.
  static void ExpectRoundTrip(const Bag& bag, bool compressed, const std::string& name) {
    const fs::path out = Path("imported_" + name);
    const BagImportSummary summary = ImportBag(bag, Options(), out);
    EXPECT_EQ(summary.image_topic, compressed ? "/camera/color/image_raw/compressed" : "/camera/color/image_raw");
    EXPECT_EQ(summary.camera_info_topic, "/camera/color/camera_info");
    EXPECT_EQ(summary.world_frame, "world");
    EXPECT_EQ(summary.camera_frame, "camera_color_optical_frame");
    EXPECT_EQ(summary.tf_edges, 8u);
    EXPECT_EQ(summary.moving_tf_edges, 2u);
    EXPECT_NEAR(summary.largest_tf_gap_s, 0.034, 1e-12);
    const Capture imported = ReadCapture(out);
    // Gravity from the IMU rigid to the wrist: 10 readings, the arm's accelerations cancelling.
    EXPECT_EQ(summary.imu_topic, "/imu/data");
    EXPECT_EQ(summary.imu_samples, 10u);
    ASSERT_TRUE(imported.gravity.has_value()) << summary.no_gravity;
    EXPECT_LT(std::acos(std::min(1.0, imported.gravity->dot(Gravity()))), 1e-6);
    ASSERT_EQ(imported.frames.size(), original_->frames.size());
    EXPECT_EQ(imported.camera, original_->camera);
    for (std::size_t i = 0; i < imported.frames.size(); ++i) {
      const Rigid3d& a = imported.frames[i].world_from_camera;
      const Rigid3d& b = original_->frames[i].world_from_camera;
      EXPECT_LT((a.translation - b.translation).norm(), 1e-6) << name << " frame " << i;
      EXPECT_LT(a.rotation.angularDistance(b.rotation), 1e-6) << name << " frame " << i;
      ASSERT_TRUE(imported.frames[i].stamp_s.has_value());
      EXPECT_NEAR(*imported.frames[i].stamp_s, 100.0 + 0.1 * i - 0.05, 1e-9);
      if (compressed) {
        EXPECT_EQ(ReadFileToString(imported.ImagePath(i)), ReadFileToString(original_->ImagePath(i))) << name << " frame " << i;
      } else {
        const cv::Mat difference = ReadColorImage(imported.ImagePath(i)) != ReadColorImage(original_->ImagePath(i));
        EXPECT_EQ(cv::countNonZero(difference.reshape(1)), 0) << name << " frame " << i;
      }
    }
  }

  // Imports `bag` with `options`, expects an error containing `text`, and no capture folder.
  static void ExpectError(const Bag& bag, const BagImportOptions& options, const std::string& text) {
    const fs::path out = Path("failed");
    try {
      ImportBag(bag, options, out);
      ADD_FAILURE() << "no error, expected '" << text << "'";
    } catch (const std::runtime_error& error) {
      EXPECT_NE(std::string(error.what()).find(text), std::string::npos) << error.what();
    }
    EXPECT_FALSE(fs::exists(out));
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_->path())) {
      EXPECT_EQ(entry.path().filename().string().find(".importing-"), std::string::npos) << "staging folder left";
    }
  }

  static testing::ScopedTempDir* dir_;
  static Capture* original_;
};

testing::ScopedTempDir* BagImport::dir_ = nullptr;
Capture* BagImport::original_ = nullptr;

TEST_F(BagImport, Ros1BagsOfEveryChunkCompression) {
  ExpectRoundTrip(*OpenRos1Bag(WriteRos1("compressed", "none")), true, "ros1_none");
  ExpectRoundTrip(*OpenRos1Bag(WriteRos1("compressed", "bz2")), true, "ros1_bz2");
  ExpectRoundTrip(*OpenRos1Bag(WriteRos1("raw", "lz4")), false, "ros1_lz4_raw");
}

TEST_F(BagImport, McapOfEveryChunkCompression) {
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("compressed", "mcap", "none", false)), true, "mcap_none");
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("compressed", "mcap", "lz4", false)), true, "mcap_lz4");
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("raw", "mcap", "zstd", true)), false, "mcap_zstd_raw_folder");
}

TEST_F(BagImport, Sqlite3BagsAsFileAndFolder) {
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("raw", "sqlite3", "none", false)), false, "db3_raw");
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("compressed", "sqlite3", "none", true)), true, "db3_folder");
}

TEST_F(BagImport, BagsCompressedByRosbag2PerFileOrPerMessage) {
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("raw", "sqlite3", "none", true, "file")), false, "db3_file_zstd");
  ExpectRoundTrip(*OpenRos2Bag(WriteRos2("compressed", "mcap", "none", true, "message")), true, "mcap_message_zstd");
}

TEST_F(BagImport, KeyframesByCountAndByMotion) {
  const std::unique_ptr<Bag> bag = OpenRos2Bag(WriteRos2("compressed", "mcap", "zstd", false));
  BagImportOptions options = Options();
  options.every = 2;
  EXPECT_EQ(ImportBag(*bag, options, Path("every2")).frames, 3u);
  options.every = 1;
  options.min_baseline_m = 1e3;  // nothing moves a kilometre: the first image only
  EXPECT_EQ(ImportBag(*bag, options, Path("baseline")).frames, 1u);
}

// An IMU whose readings do not look like gravity at rest states none, and says why; one named
// that the bag lacks is an error.
TEST_F(BagImport, GravityOnlyWhereTheImuReadsIt) {
  nlohmann::json recipe = nlohmann::json::parse(ReadFileToString(Path("compressed.json")));
  int k = 0;
  for (nlohmann::json& message : recipe["messages"]) {
    if (message["kind"] != "imu") continue;
    // The arm accelerating at 3 m/s^2, back and forth along the IMU's y.
    message["linear_acceleration"][1] = message["linear_acceleration"][1].get<double>() + (k++ % 4 < 2 ? 3.0 : -3.0);
  }
  WriteJsonAtomically(Path("shaken.json"), recipe);
  const BagImportSummary shaken = ImportBag(*OpenRos1Bag(WriteRos1("shaken", "none")), Options(), Path("shaken"));
  EXPECT_FALSE(shaken.gravity);
  EXPECT_NE(shaken.no_gravity.find("the readings disagree"), std::string::npos) << shaken.no_gravity;
  EXPECT_FALSE(ReadCapture(Path("shaken")).gravity);
  BagImportOptions options = Options();
  options.imu_topic = "none";
  EXPECT_FALSE(ImportBag(*OpenRos1Bag(WriteRos1("compressed", "none")), options, Path("no_imu")).gravity);
  options.imu_topic = "/imu/other";
  ExpectError(*OpenRos1Bag(WriteRos1("compressed", "none")), options, "no sensor_msgs/Imu on topic '/imu/other'");
}

TEST_F(BagImport, ImagesBeforeTfBeganAreLeftOutWhileFew) {
  // Without the clock offset the first image's stamp comes before TF's first sample.
  const std::unique_ptr<Bag> bag = OpenRos2Bag(WriteRos2("compressed", "mcap", "zstd", false));
  BagImportOptions options;
  options.max_outside_tf_fraction = 0.25;
  const BagImportSummary summary = ImportBag(*bag, options, Path("trimmed"));
  EXPECT_EQ(summary.outside_tf, 1u);
  EXPECT_EQ(summary.frames, 4u);
  EXPECT_NEAR(summary.first_stamp_s, 100.05, 1e-9);
  options.max_outside_tf_fraction = 0.1;  // 1 of 5 is too many
  ExpectError(*bag, options, "1 of 5 images outside TF's samples, the first: image 0");
}

TEST_F(BagImport, BadBagsGiveOneErrorAndNoCapture) {
  const fs::path good = WriteRos2("compressed", "mcap", "none", false);
  const std::string bytes = ReadFileToString(good);
  WriteFileAtomically(Path("truncated.mcap"), bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(
      {
        try {
          OpenMcap(Path("truncated.mcap"));
        } catch (const std::runtime_error& error) {
          EXPECT_NE(std::string(error.what()).find("truncated"), std::string::npos) << error.what();
          throw;
        }
      },
      std::runtime_error);
  // One byte of an image inside an uncompressed chunk: the chunk's CRC fails.
  std::string corrupt = bytes;
  corrupt[bytes.size() / 2] = static_cast<char>(corrupt[bytes.size() / 2] ^ 0x5a);
  WriteFileAtomically(Path("corrupt.mcap"), corrupt);
  ExpectError(*OpenMcap(Path("corrupt.mcap")), Options(), "CRC mismatch");

  const std::unique_ptr<Bag> bag = OpenMcap(good);
  BagImportOptions options = Options();
  options.image_topic = "/camera/depth/image_raw";
  ExpectError(*bag, options, "no images on topic '/camera/depth/image_raw'");
  options = Options();
  options.world_frame = "odom";
  ExpectError(*bag, options, "TF does not connect 'odom'");
  options = Options();
  options.time_offset_s = 0.5;
  ExpectError(*bag, options, "outside the TF samples of 'base_link' -> 'wrist_link'");

  // A raw image in an encoding the importer does not read.
  nlohmann::json recipe = nlohmann::json::parse(ReadFileToString(Path("raw.json")));
  for (nlohmann::json& message : recipe["messages"]) {
    if (message["kind"] == "image") message["encoding"] = "yuv422";
  }
  WriteJsonAtomically(Path("yuv.json"), recipe);
  ExpectError(*OpenRos1Bag(WriteRos1("yuv", "none")), Options(), "encoding 'yuv422' is not read");
  ExpectError(*OpenRos2Bag(WriteRos2("yuv", "sqlite3", "none", false)), Options(), "encoding 'yuv422' is not read");

  // A bag folder whose metadata asks for what is not read.
  const fs::path folder = WriteRos2("compressed", "mcap", "zstd", true);
  const std::string metadata = ReadFileToString(folder / "metadata.yaml");
  const auto open_error = [&](const std::string& from, const std::string& to) {
    std::string edited = metadata;
    edited.replace(edited.find(from), from.size(), to);
    WriteFileAtomically(folder / "metadata.yaml", edited);
    try {
      OpenRos2Bag(folder);
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_NE(open_error("compression_format: \"\"\n  compression_mode: \"\"", "compression_format: lz4\n  compression_mode: FILE")
                .find("compression_format: 'lz4' (known: zstd)"),
            std::string::npos);
  EXPECT_NE(open_error("storage_identifier: mcap", "storage_identifier: sqlite4").find("storage_identifier: 'sqlite4'"), std::string::npos);
  EXPECT_NE(open_error("- bag_0.mcap", "- bag_1.mcap").find("bag_1.mcap: no such file"), std::string::npos);
  WriteFileAtomically(folder / "metadata.yaml", metadata);

  // A ROS 1 bag cut short.
  const std::string ros1 = ReadFileToString(WriteRos1("compressed", "bz2"));
  WriteFileAtomically(Path("truncated.bag"), ros1.substr(0, ros1.size() * 2 / 3));
  ExpectError(*OpenRos1Bag(Path("truncated.bag")), Options(), "truncated");
}

}  // namespace
}  // namespace mvf
