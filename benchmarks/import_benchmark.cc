// Importer suite: a generated 60-frame 640x480 capture written out by independent writers in
// every format the importers read (ROS 1 bags by python3-rosbag, MCAP by @mcap/core, rosbag2
// sqlite3 by the sqlite3 command line, transforms.json / TUM / BOP by a Python script), then
// imported back: time (median of 3), the file size, the largest pose error against the original
// capture and whether every image came back, in one table; writes JSON.
//   build/benchmarks/import_benchmark [--frames 60] [--json out.json]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "mvf/import/bag_import.h"
#include "mvf/import/text_captures.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/image_io.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/text_table.h"

namespace {

namespace fs = std::filesystem;

void Shell(const std::string& command) {
  if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
}

std::uintmax_t SizeOf(const fs::path& path) {
  if (fs::is_regular_file(path)) return fs::file_size(path);
  std::uintmax_t total = 0;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(path)) {
    if (entry.is_regular_file()) total += entry.file_size();
  }
  return total;
}

struct Row {
  std::string format, images;
  fs::path input;
  std::function<void(const fs::path& out)> import;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Importer benchmark: time and round-trip accuracy per format.");
  int frames = 60;
  std::string json_path = "import_benchmark.json";
  app.add_option("--frames", frames, "frames of the capture");
  app.add_option("--json", json_path, "where to write the results");
  CLI11_PARSE(app, argc, argv);

  const fs::path scratch = fs::temp_directory_path() / "mvf_import_benchmark";
  fs::remove_all(scratch);
  mvf::SynthOptions options;
  options.num_frames = frames;
  mvf::Synthesize(options, scratch / "capture", false);
  const mvf::Capture original = mvf::ReadCapture(scratch / "capture");
  fs::create_directories(scratch / "raw");
  for (std::size_t i = 0; i < original.frames.size(); ++i) {
    cv::Mat rgb;
    cv::cvtColor(mvf::ReadColorImage(original.ImagePath(i)), rgb, cv::COLOR_BGR2RGB);
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.rgb", i);
    mvf::WriteFileAtomically(scratch / "raw" / name, {reinterpret_cast<const char*>(rgb.data), rgb.total() * 3});
  }
  const fs::path testdata = MVF_IMPORT_TESTDATA, writers = MVF_IMPORT_WRITERS;
  const std::string python = "/usr/bin/python3 ", capture = (scratch / "capture").string();
  Shell(python + (testdata / "capture_to_recipe.py").string() + " " + capture + " " + (scratch / "compressed.json").string());
  Shell(python + (testdata / "capture_to_recipe.py").string() + " " + capture + " " + (scratch / "raw.json").string() + " --raw-dir " +
        (scratch / "raw").string());
  const auto ros1 = [&](const std::string& recipe, const std::string& compression) {
    const fs::path bag = scratch / (recipe + "_" + compression + ".bag");
    Shell(python + (testdata / "write_ros1_bag.py").string() + " " + (scratch / (recipe + ".json")).string() + " " + bag.string() +
          " --compression " + compression);
    return bag;
  };
  const auto ros2 = [&](const std::string& recipe, const std::string& storage, const std::string& compression) {
    const fs::path bag = scratch / (recipe + "_" + storage + "_" + compression);
    Shell("node " + (writers / "write_ros2_bag.mjs").string() + " " + (scratch / (recipe + ".json")).string() + " " + bag.string() +
          " --storage " + storage + " --compression " + compression + " --folder");
    return bag;
  };
  const auto text = [&](const std::string& format) {
    const fs::path out = scratch / format;
    Shell(python + (testdata / "write_text_formats.py").string() + " " + capture + " " + out.string() + " --format " + format);
    return out;
  };
  mvf::BagImportOptions bag_options;
  bag_options.time_offset_s = 0.05;
  const auto bag_row = [&](const std::string& format, const std::string& images, const fs::path& bag, bool ros2_bag) {
    return Row{format, images, bag, [=](const fs::path& out) {
                 const std::unique_ptr<mvf::Bag> opened = ros2_bag ? mvf::OpenRos2Bag(bag) : mvf::OpenRos1Bag(bag);
                 mvf::ImportBag(*opened, bag_options, out);
               }};
  };
  std::vector<Row> rows = {
      bag_row("ROS 1 bag, uncompressed", "raw rgb8", ros1("raw", "none"), false),
      bag_row("ROS 1 bag, lz4", "raw rgb8", ros1("raw", "lz4"), false),
      bag_row("ROS 1 bag, bz2", "png", ros1("compressed", "bz2"), false),
      bag_row("ROS 2 MCAP, uncompressed", "raw rgb8", ros2("raw", "mcap", "none"), true),
      bag_row("ROS 2 MCAP, lz4", "raw rgb8", ros2("raw", "mcap", "lz4"), true),
      bag_row("ROS 2 MCAP, zstd", "png", ros2("compressed", "mcap", "zstd"), true),
      bag_row("ROS 2 sqlite3", "raw rgb8", ros2("raw", "sqlite3", "none"), true),
      bag_row("ROS 2 sqlite3", "png", ros2("compressed", "sqlite3", "none"), true),
  };
  const fs::path transforms = text("transforms"), tum = text("tum"), bop = text("bop");
  rows.push_back({"transforms.json", "png", transforms, [&](const fs::path& out) { mvf::ImportTransformsJson(transforms / "transforms.json", out); }});
  rows.push_back({"TUM RGB-D", "png", tum, [&](const fs::path& out) {
                    mvf::TumImportOptions tum_options;
                    tum_options.camera = original.camera;
                    mvf::ImportTumRgbd(tum, tum_options, out);
                  }});
  rows.push_back({"BOP scene", "png", bop, [&](const fs::path& out) { mvf::ImportBopScene(bop / "test" / "000001", {}, out); }});

  mvf::TextTable table({"format", "images", "input MB", "import s", "max pose err m", "max rot err deg", "images equal", "< 5 s"});
  nlohmann::json results = nlohmann::json::array();
  for (const Row& row : rows) {
    std::vector<double> seconds;
    fs::path out;
    for (int run = 0; run < 3; ++run) {
      out = scratch / ("imported_" + std::to_string(&row - rows.data()) + "_" + std::to_string(run));
      const auto start = std::chrono::steady_clock::now();
      row.import(out);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    const mvf::Capture imported = mvf::ReadCapture(out);
    double translation = 0, rotation = 0;
    std::size_t equal = 0;
    for (std::size_t i = 0; i < std::min(imported.frames.size(), original.frames.size()); ++i) {
      translation = std::max(translation, (imported.frames[i].world_from_camera.translation - original.frames[i].world_from_camera.translation).norm());
      rotation = std::max(rotation, mvf::RotationDistanceDeg(imported.frames[i].world_from_camera, original.frames[i].world_from_camera));
      const cv::Mat difference = mvf::ReadColorImage(imported.ImagePath(i)) != mvf::ReadColorImage(original.ImagePath(i));
      if (cv::countNonZero(difference.reshape(1)) == 0) ++equal;
    }
    char buffer[6][32];
    std::snprintf(buffer[0], 32, "%.1f", SizeOf(row.input) / 1e6);
    std::snprintf(buffer[1], 32, "%.2f", seconds[1]);
    std::snprintf(buffer[2], 32, "%.1e", translation);
    std::snprintf(buffer[3], 32, "%.1e", rotation);
    std::snprintf(buffer[4], 32, "%zu/%zu", equal, original.frames.size());
    table.AddRow({row.format, row.images, buffer[0], buffer[1], buffer[2], buffer[3], buffer[4], seconds[1] < 5 ? "yes" : "no"});
    results.push_back({{"format", row.format}, {"images", row.images}, {"input_bytes", SizeOf(row.input)}, {"import_s", seconds[1]},
                       {"frames", imported.frames.size()}, {"max_translation_error_m", translation},
                       {"max_rotation_error_deg", rotation}, {"images_equal", equal}});
  }
  std::printf("%d frames of %dx%d, median of 3 imports, two cores\n%s", frames, original.camera.width, original.camera.height,
              table.ToString().c_str());
  mvf::WriteJsonAtomically(json_path, {{"frames", frames}, {"rows", results}});
  fs::remove_all(scratch);
  return 0;
}
