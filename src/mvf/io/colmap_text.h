// COLMAP text models (cameras.txt, images.txt, points3D.txt), so captures can come from COLMAP and
// results open in COLMAP. COLMAP puts the centre of the top-left pixel at (0.5, 0.5), mvfusion at
// (0, 0): principal points are shifted by 0.5 on the way in and out.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/io/capture.h"

namespace mvf {

struct ColmapImage {
  int image_id = 0;
  int camera_id = 0;
  std::string name;  // relative to the image folder
  Rigid3d camera_from_world;
};

struct ColmapPoint {
  Eigen::Vector3d position;
  std::vector<int> image_ids;  // the images of its track, once each
};

struct ColmapModel {
  std::map<int, Camera> cameras;  // by camera id, mvfusion pixel convention
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint> points;  // empty when points3D.txt is absent
};

// A camera as COLMAP names it: the model with the fewest parameters that holds it exactly
// (PINHOLE without distortion, OPENCV with k1 k2 p1 p2, FULL_OPENCV where k3 != 0, its k4..k6 zero)
// and its parameters in COLMAP's pixel convention. The one mapping that the text model's writer
// and the COLMAP backend's `--ImageReader.camera_params` share.
struct ColmapCameraParams {
  std::string model;
  std::vector<double> params;
};
ColmapCameraParams ToColmapCamera(const Camera& camera);

// Reads cameras.txt, images.txt and, when present, points3D.txt of `folder`. Supports the camera
// models SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV and FULL_OPENCV (without its
// rational coefficients k4..k6, which mvfusion's camera does not have). Throws
// std::runtime_error naming the file, the line and the problem.
ColmapModel ReadColmapText(const std::filesystem::path& folder);

// Writes cameras.txt (each camera as ToColmapCamera names it), images.txt (no 2D points) and an
// empty points3D.txt into `folder`, each atomically.
void WriteColmapText(const ColmapModel& model, const std::filesystem::path& folder);

// One COLMAP camera per distinct camera, one image per frame (ids from 1, in frame order).
ColmapModel ColmapModelFromFrames(const std::vector<CaptureFrame>& frames);

// Frames in image-name order with each image's camera; the most common camera becomes the shared
// one and the others are per-frame overrides. Image names become `image_prefix / name`.
Capture CaptureFromColmap(const ColmapModel& model, const std::filesystem::path& capture_folder,
                          const std::filesystem::path& image_prefix);

}  // namespace mvf
