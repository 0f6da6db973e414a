#include "mvf/io/capture.h"

#include <algorithm>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"

namespace mvf {

namespace {

Camera ReadCamera(const JsonFields& fields, const nlohmann::json& value, const std::string& field) {
  Camera camera;
  camera.width = fields.Integer(fields.Member(value, field, "width"), Field(field, "width"));
  camera.height = fields.Integer(fields.Member(value, field, "height"), Field(field, "height"));
  camera.fx = fields.Number(fields.Member(value, field, "fx"), Field(field, "fx"));
  camera.fy = fields.Number(fields.Member(value, field, "fy"), Field(field, "fy"));
  camera.cx = fields.Number(fields.Member(value, field, "cx"), Field(field, "cx"));
  camera.cy = fields.Number(fields.Member(value, field, "cy"), Field(field, "cy"));
  if (const nlohmann::json* distortion = fields.OptionalMember(value, field, "distortion")) {
    const std::string at = Field(field, "distortion");
    fields.Array(*distortion, at);
    if (distortion->size() != 4 && distortion->size() != 5) {
      fields.Fail(at, "expected [k1, k2, p1, p2, k3] (4 or 5 numbers), got " +
                          std::to_string(distortion->size()));
    }
    for (std::size_t i = 0; i < distortion->size(); ++i) {
      camera.distortion[i] = fields.Number((*distortion)[i], Field(at, i));
    }
  }
  std::string why;
  if (!camera.Check(&why)) fields.Fail(field, why);
  return camera;
}

nlohmann::json CameraToJson(const Camera& camera) {
  nlohmann::json json = {{"width", camera.width}, {"height", camera.height}, {"fx", camera.fx},
                         {"fy", camera.fy},       {"cx", camera.cx},         {"cy", camera.cy}};
  if (camera.HasDistortion()) json["distortion"] = camera.distortion;
  return json;
}

// A relative path inside the capture folder: no absolute paths, no empty names, and none that
// leaves the folder through "..", so that a capture from elsewhere opens only its own files.
std::string ReadRelativePath(const JsonFields& fields, const nlohmann::json& value,
                             const std::string& field) {
  const std::string path = fields.String(value, field);
  if (path.empty()) fields.Fail(field, "empty path");
  if (std::filesystem::path(path).is_absolute()) {
    fields.Fail(field, "must be relative to the capture folder, got " + path);
  }
  const std::filesystem::path normal = std::filesystem::path(path).lexically_normal();
  if (!normal.empty() && *normal.begin() == "..") {
    fields.Fail(field, "must stay inside the capture folder, got " + path);
  }
  return path;
}

KnownObject ReadKnownObject(const JsonFields& fields, const std::filesystem::path& folder,
                            const nlohmann::json& value, const std::string& field) {
  KnownObject object;
  object.name = fields.String(fields.Member(value, field, "name"), Field(field, "name"));
  if (object.name.empty()) fields.Fail(Field(field, "name"), "empty name");
  object.mesh = ReadRelativePath(fields, fields.Member(value, field, "mesh"), Field(field, "mesh"));
  if (!std::filesystem::is_regular_file(folder / object.mesh)) {
    fields.Fail(Field(field, "mesh"), "mesh file not found: " + (folder / object.mesh).string());
  }
  if (const nlohmann::json* scale = fields.OptionalMember(value, field, "mesh_scale")) {
    object.mesh_scale = fields.PositiveNumber(*scale, Field(field, "mesh_scale"));
  }
  if (const nlohmann::json* symmetry = fields.OptionalMember(value, field, "symmetry")) {
    const std::string name = fields.String(*symmetry, Field(field, "symmetry"));
    if (name == "none") {
      object.symmetry = Symmetry::kNone;
    } else if (name == "cylindrical") {
      object.symmetry = Symmetry::kCylindrical;
    } else {
      fields.Fail(Field(field, "symmetry"), "expected \"none\" or \"cylindrical\", got \"" + name + "\"");
    }
  }
  if (const nlohmann::json* cuboid = fields.OptionalMember(value, field, "cuboid")) {
    const std::string at = Field(field, "cuboid");
    const Eigen::Vector3d center = fields.Vector3(fields.Member(*cuboid, at, "center"), Field(at, "center"));
    const Eigen::Vector3d size = fields.Vector3(fields.Member(*cuboid, at, "size"), Field(at, "size"));
    if ((size.array() <= 0).any()) fields.Fail(Field(at, "size"), "sizes must be positive");
    object.cuboid = Eigen::AlignedBox3d(center - 0.5 * size, center + 0.5 * size);
  }
  return object;
}

// Decodes every frame's image in parallel and checks it against its camera; throws for the first
// bad frame, naming scene.json's field. With `keep`, returns the images; else drops each after
// its check (validation without holding every image).
std::vector<cv::Mat> DecodeImages(const Capture& capture, bool keep) {
  std::vector<std::string> problems(capture.frames.size());
  std::vector<cv::Mat> images(keep ? capture.frames.size() : 0);
  tbb::parallel_for(std::size_t{0}, capture.frames.size(), [&](std::size_t i) {
    const std::filesystem::path path = capture.ImagePath(i);
    if (!std::filesystem::is_regular_file(path)) {
      problems[i] = "image not found: " + path.string();
      return;
    }
    const Camera& camera = capture.frames[i].camera;
    auto check_size = [&](const cv::Size& size) {
      if (size.width == camera.width && size.height == camera.height) return true;
      problems[i] = path.string() + " is " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                    " but its camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height);
      return false;
    };
    // The header's size first: a wrong or huge image is refused before it is decoded.
    if (const std::optional<cv::Size> stated = ReadImageHeaderSize(path); stated && !check_size(*stated)) return;
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      problems[i] = "cannot decode image (corrupt or unsupported format): " + path.string();
      return;
    }
    if (!check_size(image.size())) return;
    if (keep) images[i] = std::move(image);
  });
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (!problems[i].empty()) {
      JsonFields(capture.folder / "scene.json").Fail(Field(Field("frames", i), "image"), problems[i]);
    }
  }
  return images;
}

}  // namespace

double Sigmas(const Rigid3d& delta, const PoseAccuracy& sigma) {
  return std::max(RotationDistanceDeg(delta, Rigid3d()) / sigma.rotation_deg, delta.translation.norm() / sigma.translation_m);
}

std::vector<Camera> Capture::Cameras() const {
  std::vector<Camera> cameras;
  for (const CaptureFrame& frame : frames) cameras.push_back(frame.camera);
  return cameras;
}

std::vector<Rigid3d> Capture::WorldFromCameras() const {
  std::vector<Rigid3d> poses;
  for (const CaptureFrame& frame : frames) poses.push_back(frame.world_from_camera);
  return poses;
}

Capture ReadCapture(const std::filesystem::path& folder_or_file, const CaptureReadOptions& options) {
  const bool is_file = std::filesystem::is_regular_file(folder_or_file);
  Capture capture;
  capture.folder = is_file ? folder_or_file.parent_path() : folder_or_file;
  if (capture.folder.empty()) capture.folder = ".";
  const std::filesystem::path file = is_file ? folder_or_file : folder_or_file / "scene.json";
  if (!is_file && !std::filesystem::is_directory(folder_or_file)) {
    throw std::runtime_error(folder_or_file.string() + ": capture folder not found");
  }
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const std::string format = fields.String(fields.Member(root, "", "format"), "format");
  if (format != kCaptureFormat) {
    fields.Fail("format", "expected \"" + std::string(kCaptureFormat) + "\", got \"" + format + "\"");
  }
  capture.camera = ReadCamera(fields, fields.Member(root, "", "camera"), "camera");
  if (const nlohmann::json* mask = fields.OptionalMember(fields.Member(root, "", "camera"), "camera", "mask")) {
    capture.camera_mask = ReadRelativePath(fields, *mask, "camera.mask");
    if (!std::filesystem::is_regular_file(capture.folder / capture.camera_mask)) {
      fields.Fail("camera.mask", "mask image not found: " + (capture.folder / capture.camera_mask).string());
    }
  }
  const nlohmann::json& frames = fields.Array(fields.Member(root, "", "frames"), "frames");
  if (frames.empty()) fields.Fail("frames", "no frames");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string at = Field("frames", i);
    CaptureFrame frame;
    frame.image = ReadRelativePath(fields, fields.Member(frames[i], at, "image"), Field(at, "image"));
    frame.world_from_camera =
        fields.Rigid(fields.Member(frames[i], at, "world_from_camera"), Field(at, "world_from_camera"));
    if (const nlohmann::json* camera = fields.OptionalMember(frames[i], at, "camera")) {
      frame.camera = ReadCamera(fields, *camera, Field(at, "camera"));
      frame.has_own_camera = true;
    } else {
      frame.camera = capture.camera;
    }
    if (const nlohmann::json* stamp = fields.OptionalMember(frames[i], at, "stamp_s")) {
      frame.stamp_s = fields.Number(*stamp, Field(at, "stamp_s"));
    }
    capture.frames.push_back(std::move(frame));
  }
  if (const nlohmann::json* objects = fields.OptionalMember(root, "", "objects")) {
    fields.Array(*objects, "objects");
    std::set<std::string> names;
    for (std::size_t j = 0; j < objects->size(); ++j) {
      KnownObject object = ReadKnownObject(fields, capture.folder, (*objects)[j], Field("objects", j));
      if (!names.insert(object.name).second) {
        fields.Fail(Field(Field("objects", j), "name"), "duplicate object name \"" + object.name + "\"");
      }
      capture.objects.push_back(std::move(object));
    }
  }
  if (const nlohmann::json* accuracy = fields.OptionalMember(root, "", "pose_accuracy")) {
    capture.pose_accuracy = PoseAccuracy{
        fields.PositiveNumber(fields.Member(*accuracy, "pose_accuracy", "rotation_deg"), "pose_accuracy.rotation_deg"),
        fields.PositiveNumber(fields.Member(*accuracy, "pose_accuracy", "translation_m"), "pose_accuracy.translation_m")};
  }
  if (const nlohmann::json* gravity = fields.OptionalMember(root, "", "gravity")) {
    const Eigen::Vector3d direction = fields.Vector3(*gravity, "gravity");
    if (!(direction.norm() > 1e-9)) fields.Fail("gravity", "must be a direction, not zero");
    capture.gravity = direction.normalized();
  }
  if (!capture.camera_mask.empty()) {
    for (std::size_t i = 0; i < capture.frames.size(); ++i) {
      const Camera& camera = capture.frames[i].camera;
      if (camera.width != capture.camera.width || camera.height != capture.camera.height) {
        fields.Fail(Field(Field("frames", i), "camera"), "has another image size than camera, whose mask covers every frame");
      }
    }
  }
  if (options.check_images) {
    DecodeImages(capture, /*keep=*/false);
    ReadCameraMask(capture);
  }
  return capture;
}

cv::Mat ReadCameraMask(const Capture& capture) {
  if (capture.camera_mask.empty()) return cv::Mat();
  const std::filesystem::path path = capture.folder / capture.camera_mask;
  const JsonFields fields(capture.folder / "scene.json");
  const cv::Mat mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (mask.empty()) fields.Fail("camera.mask", "cannot decode image (corrupt or unsupported format): " + path.string());
  if (mask.cols != capture.camera.width || mask.rows != capture.camera.height) {
    fields.Fail("camera.mask", path.string() + " is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                                   " but the camera is " + std::to_string(capture.camera.width) + "x" +
                                   std::to_string(capture.camera.height));
  }
  cv::Mat binary;
  cv::threshold(mask, binary, 127, 255, cv::THRESH_BINARY);
  return binary;
}

void WriteCapture(const Capture& capture) {
  nlohmann::json root;
  root["format"] = kCaptureFormat;
  root["camera"] = CameraToJson(capture.camera);
  if (!capture.camera_mask.empty()) root["camera"]["mask"] = capture.camera_mask;
  root["frames"] = nlohmann::json::array();
  for (const CaptureFrame& frame : capture.frames) {
    nlohmann::json json = {{"image", frame.image},
                           {"world_from_camera", RigidToJson(frame.world_from_camera)}};
    if (frame.has_own_camera) json["camera"] = CameraToJson(frame.camera);
    if (frame.stamp_s) json["stamp_s"] = *frame.stamp_s;
    root["frames"].push_back(std::move(json));
  }
  if (capture.pose_accuracy) {
    root["pose_accuracy"] = {{"rotation_deg", capture.pose_accuracy->rotation_deg},
                             {"translation_m", capture.pose_accuracy->translation_m}};
  }
  if (capture.gravity) root["gravity"] = Vector3ToJson(*capture.gravity);
  root["objects"] = nlohmann::json::array();
  for (const KnownObject& object : capture.objects) {
    nlohmann::json json = {{"name", object.name},
                           {"mesh", object.mesh},
                           {"mesh_scale", object.mesh_scale},
                           {"symmetry", SymmetryName(object.symmetry)}};
    if (object.cuboid) {
      json["cuboid"] = {{"center", Vector3ToJson(object.cuboid->center())},
                        {"size", Vector3ToJson(object.cuboid->sizes())}};
    }
    root["objects"].push_back(std::move(json));
  }
  WriteJsonAtomically(capture.folder / "scene.json", root);
}

std::vector<cv::Mat> ReadCaptureImages(const Capture& capture) {
  std::vector<cv::Mat> images = DecodeImages(capture, /*keep=*/true);
  ReadCameraMask(capture);  // the checks of check_images, the mask's too
  return images;
}

std::string_view SymmetryName(Symmetry symmetry) {
  return symmetry == Symmetry::kNone ? "none" : "cylindrical";
}

std::string CaptureName(const std::filesystem::path& capture_folder) {
  return std::filesystem::absolute(capture_folder / "scene.json").parent_path().filename().string();
}

}  // namespace mvf
