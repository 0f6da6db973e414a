#include <cstdio>

#include "mvf/cli/commands.h"
#include "mvf/cli/common.h"
#include "mvf/io/capture.h"
#include "mvf/io/colmap_text.h"
#include "mvf/io/scene_model.h"

namespace mvf::cli {

int ImportColmapCommand(int argc, char** argv) {
  CLI::App app("Make a capture from a COLMAP text model (cameras.txt, images.txt) and its images.",
               "mvfusion import-colmap");
  std::string model_folder, image_folder, out;
  app.add_option("model", model_folder, "folder with cameras.txt and images.txt")->required();
  app.add_option("images", image_folder, "folder the image names are relative to")->required();
  app.add_option("-o,--out", out, "capture folder to create (images are copied into images/)")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  if (std::filesystem::exists(std::filesystem::path(out) / "scene.json")) {
    throw std::runtime_error(out + ": already holds a capture (scene.json)");
  }
  const ColmapModel model = ReadColmapText(model_folder);
  Capture capture = CaptureFromColmap(model, out, "images");
  for (const ColmapImage& image : model.images) {
    const std::filesystem::path source = std::filesystem::path(image_folder) / image.name;
    const std::filesystem::path target = std::filesystem::path(out) / "images" / image.name;
    if (!std::filesystem::is_regular_file(source)) throw std::runtime_error(source.string() + ": image not found");
    std::filesystem::create_directories(target.parent_path());
    std::filesystem::copy_file(source, target, std::filesystem::copy_options::overwrite_existing);
  }
  WriteCapture(capture);
  ReadCapture(out);  // validates the images against their cameras
  std::printf("import-colmap: %zu frames, %zu cameras\ncapture: %s\n", capture.frames.size(), model.cameras.size(),
              out.c_str());
  return 0;
}

int ExportColmapCommand(int argc, char** argv) {
  CLI::App app("Write a capture's cameras (or a scene model's refined ones) as a COLMAP text model.",
               "mvfusion export-colmap");
  std::string capture_folder, scene_model, out;
  app.add_option("capture", capture_folder, "capture folder (intrinsics, image names)")->required();
  app.add_option("--scene-model", scene_model, "scene_model.json whose poses replace the kinematic ones");
  app.add_option("-o,--out", out, "folder for cameras.txt, images.txt, points3D.txt")->required();
  if (const std::optional<int> code = Parse(app, argc, argv)) return *code;
  Capture capture = ReadCapture(capture_folder, {.check_images = false});
  if (!scene_model.empty()) {
    const SceneModel model = ReadSceneModel(scene_model, capture.frames.size());
    for (std::size_t i = 0; i < model.frames.size(); ++i) capture.frames[i].world_from_camera = model.frames[i].world_from_camera;
  }
  WriteColmapText(ColmapModelFromFrames(capture.frames), out);
  std::printf("export-colmap: %zu images\nmodel: %s\n", capture.frames.size(), out.c_str());
  return 0;
}

}  // namespace mvf::cli
