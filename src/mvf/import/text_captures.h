// Captures from the text formats of other tools: nerfstudio / instant-ngp `transforms.json`,
// TUM RGB-D folders and BOP scenes. Each reads its files, converts the conventions (documented
// per format in docs/formats.md), copies the images and writes the capture folder `out` all at
// once (import/capture_folder.h). Errors are std::runtime_error naming the file, the record or
// field and the problem.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "mvf/geometry/camera.h"

namespace mvf {

struct TextImportSummary {
  std::size_t frames = 0;
  std::size_t objects = 0;         // BOP: known objects (models) written
  std::size_t placed_objects = 0;  // BOP: objects of scene_gt.json in groundtruth.json
  std::size_t skipped = 0;         // TUM: images without a pose within the association limit
  std::string note;                // what the reader converted or chose, for the command's report
};

// transforms.json: `fl_x fl_y cx cy w h` (or `camera_angle_x`, from which fl_x = fl_y), the
// OPENCV distortion (k1 k2 p1 p2, k3 when given), per-frame intrinsics, camera-to-world in
// OpenGL axes (x right, y up, z back) converted to OpenCV, `applied_scale` and
// `applied_transform` undone; principal points in nerfstudio's pixel-corner convention shifted by
// -0.5 px. The images are found relative to the file's folder.
TextImportSummary ImportTransformsJson(const std::filesystem::path& file, const std::filesystem::path& out);

struct TumImportOptions {
  // The colour camera's intrinsics (TUM publishes them per sensor, fr1/fr2/fr3, on its web page;
  // the folder does not hold them); width and height 0 take the first image's size.
  Camera camera;
  // Images whose nearest pose in groundtruth.txt is farther than this are left out.
  double max_time_difference_s = 0.02;
  bool Check(std::string* why) const;
};

// A TUM RGB-D folder: rgb.txt (`timestamp filename`), groundtruth.txt (`timestamp tx ty tz qx
// qy qz qw`, the colour camera's optical centre in the world), each image paired with its
// nearest pose; the pose is interpolated between the two that bracket the image when both are
// within the limit.
TextImportSummary ImportTumRgbd(const std::filesystem::path& folder, const TumImportOptions& options,
                                const std::filesystem::path& out);

// A BOP scene folder (`scene_camera.json` with cam_K, cam_R_w2c, cam_t_w2c in mm; `rgb/` or
// `gray/` images) and the dataset's `models/` (models_info.json, obj_NNNNNN.ply in mm) as known
// objects, continuous symmetries about the model z axis as `cylindrical`; with scene_gt.json, a
// groundtruth.json of the objects' world poses (from their first image) and the cameras.
// `models` empty: the scene's ../../models.
TextImportSummary ImportBopScene(const std::filesystem::path& scene, const std::filesystem::path& models,
                                 const std::filesystem::path& out);

}  // namespace mvf
