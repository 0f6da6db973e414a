// The capture folder (input of `mvfusion run`): scene.json, images, optional known-object meshes.
// The format is documented in docs/formats.md and is a contract with outside tools.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"

namespace mvf {

inline constexpr const char* kCaptureFormat = "mvfusion-capture/1";

struct CaptureFrame {
  std::string image;  // path relative to the capture folder, as written in scene.json
  Rigid3d world_from_camera;  // from the arm's forward kinematics (approximate)
  Camera camera;              // the shared camera, or this frame's own
  bool has_own_camera = false;
  // When the image was taken, seconds on the recording's clock (an imported ROS bag's header
  // stamp, a TUM timestamp); nullopt when the capture does not say.
  std::optional<double> stamp_s;
};

// How accurate the arm's kinematic poses are: one sigma per axis of the per-frame error (the
// rotation as a rotation vector), the robot's repeatability as its maker or its user states it.
struct PoseAccuracy {
  double rotation_deg = 0;
  double translation_m = 0;
};

// How far `delta` is from the identity in units of `sigma` per axis: the larger of its rotation
// angle over sigma.rotation_deg and its translation's length over sigma.translation_m.
double Sigmas(const Rigid3d& delta, const PoseAccuracy& sigma);

enum class Symmetry { kNone, kCylindrical };

struct KnownObject {
  std::string name;
  std::string mesh;         // path relative to the capture folder (.obj or .ply)
  double mesh_scale = 1.0;  // multiplies mesh coordinates into metres
  Symmetry symmetry = Symmetry::kNone;  // kCylindrical: about the mesh z axis
  // DOPE cuboid in the mesh frame, metres; nullopt = the mesh's axis-aligned bounding box.
  std::optional<Eigen::AlignedBox3d> cuboid;
};

struct Capture {
  std::filesystem::path folder;
  Camera camera;
  std::vector<CaptureFrame> frames;
  std::vector<KnownObject> objects;
  // scene.json "pose_accuracy", where the capture states it; nullopt: Level 1 estimates it.
  std::optional<PoseAccuracy> pose_accuracy;
  // scene.json "gravity": the direction gravity pulls in the world frame (unit length), where
  // the capture states it (an IMU's, or a robot base's "down"); nullopt: unknown. The table must
  // then face against it (optim/table_plane.h).
  std::optional<Eigen::Vector3d> gravity;
  // scene.json "camera.mask": an image of the camera's size, relative to the folder, white where
  // the scene is and black where the camera always sees something else (its gripper, a cable, a
  // mount; COLMAP's camera_mask_path, nerfstudio's mask_path); empty: none.
  std::string camera_mask;

  std::filesystem::path ImagePath(std::size_t frame) const { return folder / frames[frame].image; }
  std::filesystem::path MeshPath(std::size_t object) const { return folder / objects[object].mesh; }
  // Per frame, in frame order.
  std::vector<Camera> Cameras() const;
  std::vector<Rigid3d> WorldFromCameras() const;  // the kinematic poses
};

struct CaptureReadOptions {
  // Decode every image (in parallel) to check that it exists, is not corrupt and has the size
  // of its camera. Off: only the JSON is validated.
  bool check_images = true;
};

// Reads and validates `folder`/scene.json (`folder` may also name the scene.json itself).
// Throws std::runtime_error naming the file, the field and the problem.
Capture ReadCapture(const std::filesystem::path& folder, const CaptureReadOptions& options = {});

// Every frame's image (CV_8UC3, BGR), decoded in parallel, with the checks of
// CaptureReadOptions::check_images (the same errors, the camera mask's included).
std::vector<cv::Mat> ReadCaptureImages(const Capture& capture);

// The capture's camera.mask as CV_8U, 255 where the scene is and 0 elsewhere (grey levels
// from 128 count as white); empty without one. Throws std::runtime_error naming the field when it
// does not decode or has another size than the camera.
cv::Mat ReadCameraMask(const Capture& capture);

// Writes capture.folder/scene.json atomically (images and meshes are the caller's).
void WriteCapture(const Capture& capture);

// The capture's name in titles: its folder's name.
std::string CaptureName(const std::filesystem::path& capture_folder);

std::string_view SymmetryName(Symmetry symmetry);

}  // namespace mvf
