#include "mvf/export/bop_export.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/io/bop_format.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/stage_names.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

// BOP's cameras are pinholes (cam_K alone): a frame whose camera has distortion is written
// undistorted onto the same K (returns whether it was), and the rest of the export sees that
// pinhole (Camera::WithoutDistortion).
bool WriteBopImage(const Camera& camera, const fs::path& image, const fs::path& target) {
  if (!camera.HasDistortion()) {
    fs::copy_file(image, target, fs::copy_options::overwrite_existing);
    return false;
  }
  cv::Mat k, undistorted;
  cv::eigen2cv(camera.K(), k);
  cv::undistort(ReadColorImage(image), undistorted, k, cv::Mat(camera.distortion), k);
  WriteImage(target, undistorted);
  return true;
}

// Whether the object's frame origin projects into the frame's image, in front of the camera.
bool InView(const Camera& camera, const Rigid3d& camera_from_object) {
  const Eigen::Vector3d p = camera_from_object.translation;
  return p.z() > 0 && camera.InImage(camera.Project(p));
}

}  // namespace

int BopObjectId(const Capture& capture, const std::string& name) {
  if (const std::optional<int> id = bop::ObjectIdOfName(name)) return *id;
  for (std::size_t i = 0; i < capture.objects.size(); ++i) {
    if (capture.objects[i].name == name) return static_cast<int>(i + 1);
  }
  throw std::runtime_error("object '" + name + "' is not a known object of the capture");
}

int BopImageId(const Capture& capture, std::size_t frame) {
  const std::string stem = fs::path(capture.frames[frame].image).stem().string();
  if (!stem.empty() && stem.size() <= 9 && stem.find_first_not_of("0123456789") == std::string::npos) return std::stoi(stem);
  return static_cast<int>(frame);
}

BopSceneExportSummary ExportBopScene(const Capture& capture, const std::vector<ObjectModel>& models,
                                     const std::vector<Rigid3d>& world_from_camera, const GroundTruth* truth, int scene_id,
                                     const fs::path& dataset) {
  BopSceneExportSummary summary;
  const fs::path scene = dataset / "test" / bop::Id6(scene_id);
  nlohmann::json cameras = nlohmann::json::object(), gt = nlohmann::json::object();
  for (std::size_t i = 0; i < capture.frames.size(); ++i) {
    const Camera camera = capture.frames[i].camera.WithoutDistortion();
    const Rigid3d camera_from_world = world_from_camera[i].Inverse();
    const std::string id = std::to_string(BopImageId(capture, i));
    cameras[id] = {{"cam_K", {camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0}},
                   {"cam_R_w2c", bop::RotationJson(camera_from_world.RotationMatrix())},
                   {"cam_t_w2c", bop::MillimetresJson(camera_from_world.translation)},
                   {"depth_scale", 1.0}};
    const fs::path image = capture.ImagePath(i);
    fs::create_directories(scene / "rgb");
    summary.undistorted +=
        WriteBopImage(capture.frames[i].camera, image, scene / "rgb" / (bop::Id6(BopImageId(capture, i)) + image.extension().string()));
    ++summary.images;
    if (truth == nullptr) continue;
    nlohmann::json list = nlohmann::json::array();
    for (const GroundTruthObject& object : truth->objects) {
      const Rigid3d camera_from_object = camera_from_world * object.world_from_object;
      if (!InView(camera, camera_from_object)) continue;
      list.push_back({{"obj_id", BopObjectId(capture, object.name)},
                      {"cam_R_m2c", bop::RotationJson(camera_from_object.RotationMatrix())},
                      {"cam_t_m2c", bop::MillimetresJson(camera_from_object.translation)}});
      ++summary.ground_truth_poses;
    }
    gt[id] = list;
  }
  WriteJsonAtomically(scene / "scene_camera.json", cameras);
  if (truth != nullptr) WriteJsonAtomically(scene / "scene_gt.json", gt);

  nlohmann::json info = nlohmann::json::object();
  for (const ObjectModel& model : models) {
    const int id = BopObjectId(capture, model.name);
    TriangleMesh millimetres = model.mesh;
    for (Eigen::Vector3f& vertex : millimetres.vertices) vertex *= static_cast<float>(bop::kMillimetresPerMetre);
    WriteMeshPly(dataset / "models" / bop::ModelFileName(id), millimetres, {});
    Eigen::AlignedBox3f box;
    for (const Eigen::Vector3f& vertex : millimetres.vertices) box.extend(vertex);
    // BOP's diameter: the largest distance between two vertices (over at most 4000 of them, evenly
    // strided, on large meshes: within a fraction of a millimetre of the full search).
    const std::size_t stride = std::max<std::size_t>(1, millimetres.vertices.size() / 4000);
    float diameter_squared = 0;
    for (std::size_t a = 0; a < millimetres.vertices.size(); a += stride) {
      for (std::size_t b = a + stride; b < millimetres.vertices.size(); b += stride) {
        diameter_squared = std::max(diameter_squared, (millimetres.vertices[a] - millimetres.vertices[b]).squaredNorm());
      }
    }
    nlohmann::json entry = {{"diameter", std::sqrt(diameter_squared)},
                            {"min_x", box.min().x()}, {"min_y", box.min().y()}, {"min_z", box.min().z()},
                            {"size_x", box.sizes().x()}, {"size_y", box.sizes().y()}, {"size_z", box.sizes().z()}};
    if (model.symmetry == Symmetry::kCylindrical) {
      entry["symmetries_continuous"] = {{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}};
    }
    info[std::to_string(id)] = entry;
    ++summary.models;
  }
  WriteJsonAtomically(dataset / "models" / "models_info.json", info);
  return summary;
}

std::size_t WriteBopResults(const fs::path& csv, const Capture& capture, const SceneModel& model, int scene_id) {
  double level3_s = 0;
  for (const char* stage : {stage_names::kDetection, stage_names::kPoseFusion, stage_names::kShapeDetection}) {
    const auto found = model.timings_s.find(stage);
    if (found != model.timings_s.end()) level3_s += found->second;
  }
  const double time_per_frame = model.frames.empty() ? -1 : level3_s / static_cast<double>(model.frames.size());
  std::ostringstream rows;
  rows.precision(17);
  rows << "scene_id,im_id,obj_id,score,R,t,time\n";
  std::size_t count = 0;
  for (std::size_t i = 0; i < model.frames.size(); ++i) {
    const Rigid3d camera_from_world = model.frames[i].world_from_camera.Inverse();
    const Camera camera = capture.frames[i].camera.WithoutDistortion();
    for (const SceneObject& object : model.objects) {
      const Rigid3d camera_from_object = camera_from_world * object.world_from_object;
      if (!InView(camera, camera_from_object)) continue;
      const nlohmann::json r = bop::RotationJson(camera_from_object.RotationMatrix()), t = bop::MillimetresJson(camera_from_object.translation);
      rows << scene_id << ',' << BopImageId(capture, i) << ',' << BopObjectId(capture, object.name) << ',' << object.score << ',';
      for (int k = 0; k < 9; ++k) rows << (k ? " " : "") << r[k].get<double>();
      rows << ',';
      for (int k = 0; k < 3; ++k) rows << (k ? " " : "") << t[k].get<double>();
      rows << ',' << time_per_frame << '\n';
      ++count;
    }
  }
  WriteFileAtomically(csv, rows.str());
  return count;
}

}  // namespace mvf
