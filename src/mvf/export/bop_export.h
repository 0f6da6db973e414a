// BOP (bop.felk.cvut.cz; docs/references.md) out, so that the BOP toolkit scores Level 3: a
// capture as a BOP scene (scene_camera.json, scene_gt.json, rgb/, models/ with models_info.json and
// PLYs in mm) and Level 3's poses as a BOP results CSV
// (`scene_id,im_id,obj_id,score,R,t,time`: R row-major, t in mm, camera from model).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"

namespace mvf {

// A known object's BOP id: N for a name `obj_NNNNNN` (what import-bop names them), else its
// 1-based place in the capture's objects.
int BopObjectId(const Capture& capture, const std::string& name);
// A frame's BOP image id: its image file's stem when that is a number (import-bop keeps BOP's
// ids), else the frame's index.
int BopImageId(const Capture& capture, std::size_t frame);

struct BopSceneExportSummary {
  std::size_t images = 0, models = 0, ground_truth_poses = 0;
  std::size_t undistorted = 0;  // images of a camera with distortion, written undistorted
};

// Writes `dataset`/models/ (models_info.json: diameter, extent and a continuous symmetry about z
// for `cylindrical` objects; obj_NNNNNN.ply in mm) and `dataset`/test/SCENE/ (scene_camera.json
// with cam_K and cam_R_w2c / cam_t_w2c in mm from `world_from_camera`, rgb/ with the images
// copied (undistorted onto their own K where the camera has distortion: BOP's cameras are
// pinholes, and an image copied as it is would not match its cam_K), and with `truth` scene_gt.json of each of its objects in every frame that sees it; the
// command passes the ground truth, or a run's objects when the capture has none).
// Throws std::runtime_error naming a file that cannot be written.
BopSceneExportSummary ExportBopScene(const Capture& capture, const std::vector<ObjectModel>& models,
                                     const std::vector<Rigid3d>& world_from_camera, const GroundTruth* truth, int scene_id,
                                     const std::filesystem::path& dataset);

// Level 3's objects of `model` as BOP results rows, one per object per frame whose image holds
// the object's centre in front of the camera, camera from model by the model's refined cameras;
// `time` is Level 3's seconds per frame. Returns the rows written.
std::size_t WriteBopResults(const std::filesystem::path& csv, const Capture& capture, const SceneModel& model, int scene_id);

}  // namespace mvf
