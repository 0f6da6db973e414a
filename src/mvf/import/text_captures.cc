#include "mvf/import/text_captures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "mvf/import/capture_folder.h"
#include "mvf/io/bop_format.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/ros/tf_buffer.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

// Copies `source` to `staging`/images/NNNNNN.EXT and returns the relative path.
std::string CopyImage(const fs::path& source, const fs::path& staging, std::size_t frame, const std::string& where) {
  if (!fs::is_regular_file(source)) throw std::runtime_error(where + ": image " + source.string() + " not found");
  char name[32];
  std::snprintf(name, sizeof(name), "images/%06zu", frame);
  std::string extension = source.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  const std::string relative = name + (extension == ".jpeg" ? std::string(".jpg") : extension);
  fs::create_directories(staging / "images");
  fs::copy_file(source, staging / relative, fs::copy_options::overwrite_existing);
  return relative;
}

cv::Size ImageSize(const fs::path& file) {
  const cv::Mat image = ReadColorImage(file);
  return image.size();
}

// ---- transforms.json ----

// The camera of `object`: the file's root (`shared` null; a missing size is the first image's, a
// missing principal point the image centre) or one frame over the shared camera. `*any` says
// whether `object` holds an intrinsic field.
Camera TransformsCamera(const JsonFields& fields, const nlohmann::json& object, const std::string& at, const Camera* shared,
                        const fs::path& first_image, bool* any) {
  *any = false;
  const auto number = [&](const char* key, double* value) {
    const nlohmann::json* member = fields.OptionalMember(object, at, key);
    if (member != nullptr) {
      *value = fields.Number(*member, Field(at, key));
      *any = true;
    }
    return member != nullptr;
  };
  if (const nlohmann::json* model = fields.OptionalMember(object, at, "camera_model")) {
    const std::string name = fields.String(*model, Field(at, "camera_model"));
    if (name != "OPENCV" && name != "PINHOLE" && name != "SIMPLE_PINHOLE") {
      fields.Fail(Field(at, "camera_model"), "'" + name + "' is not read (OPENCV, PINHOLE; undistort fisheye images first)");
    }
  }
  Camera camera = shared ? *shared : Camera{};
  double w = camera.width, h = camera.height;
  number("w", &w);
  number("h", &h);
  if (!shared && (w == 0 || h == 0)) {
    const cv::Size size = ImageSize(first_image);
    w = size.width;
    h = size.height;
  }
  camera.width = static_cast<int>(std::lround(w));
  camera.height = static_cast<int>(std::lround(h));
  // Principal points in the file's pixel-corner convention (the centre of pixel 0 at 0.5).
  double cx = shared ? camera.cx + 0.5 : 0.5 * w, cy = shared ? camera.cy + 0.5 : 0.5 * h;
  double angle_x = 0;
  if (number("camera_angle_x", &angle_x)) camera.fx = camera.fy = 0.5 * w / std::tan(0.5 * angle_x);
  if (number("fl_x", &camera.fx) && !number("fl_y", &camera.fy)) camera.fy = camera.fx;
  number("fl_y", &camera.fy);
  number("cx", &cx);
  number("cy", &cy);
  camera.cx = cx - 0.5;
  camera.cy = cy - 0.5;
  const char* keys[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) number(keys[i], &camera.distortion[i]);
  double k4 = 0;
  if (number("k4", &k4) && k4 != 0) fields.Fail(Field(at, "k4"), "a fisheye coefficient is not read (OPENCV k1 k2 p1 p2 [k3] only)");
  return camera;
}

// ---- TUM ----

// Seconds as printed by TUM ("1305031102.175304") to nanoseconds, without the rounding of a double.
RosTimeNs ParseStamp(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  long double seconds = 0;
  try {
    seconds = std::stold(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(static_cast<double>(seconds))) throw std::runtime_error(where + ": '" + text + "' is not a timestamp");
  return static_cast<RosTimeNs>(std::llroundl(seconds * 1e9L));
}

// The lines of a TUM text file without comments and blank lines, split at whitespace.
std::vector<std::pair<std::size_t, std::vector<std::string>>> ReadTable(const fs::path& file) {
  std::ifstream stream(file);
  if (!stream) throw std::runtime_error(file.string() + ": cannot be read");
  std::vector<std::pair<std::size_t, std::vector<std::string>>> rows;
  std::string line;
  for (std::size_t number = 1; std::getline(stream, line); ++number) {
    const std::size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    std::istringstream words(line);
    std::vector<std::string> row;
    for (std::string word; words >> word;) row.push_back(word);
    rows.emplace_back(number, std::move(row));
  }
  return rows;
}

double ParseNumber(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value)) throw std::runtime_error(where + ": '" + text + "' is not a number");
  return value;
}

// ---- BOP ----

Eigen::Matrix3d Matrix3(const JsonFields& fields, const nlohmann::json& value, const std::string& at) {
  const nlohmann::json& array = fields.Array(value, at, 9);
  Eigen::Matrix3d matrix;
  for (int i = 0; i < 9; ++i) matrix(i / 3, i % 3) = fields.Number(array[i], Field(at, i));
  return matrix;
}

Eigen::Vector3d Vector3(const JsonFields& fields, const nlohmann::json& value, const std::string& at) {
  const nlohmann::json& array = fields.Array(value, at, 3);
  return {fields.Number(array[0], Field(at, 0)), fields.Number(array[1], Field(at, 1)), fields.Number(array[2], Field(at, 2))};
}

Rigid3d RigidFromRt(const JsonFields& fields, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation, const std::string& at) {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  matrix.topLeftCorner<3, 3>() = rotation;
  matrix.topRightCorner<3, 1>() = translation;
  std::string why;
  const std::optional<Rigid3d> rigid = Rigid3d::FromMatrix(matrix, kRotationTolerance, &why);
  if (!rigid) fields.Fail(at, "not a rigid transform: " + why);
  return *rigid;
}

// BOP keeps an image's id as a JSON key; scenes list them in increasing order.
std::vector<std::pair<int, const nlohmann::json*>> ById(const JsonFields& fields, const nlohmann::json& root) {
  if (!root.is_object()) fields.Fail("", "expected an object of image ids");
  std::vector<std::pair<int, const nlohmann::json*>> entries;
  for (const auto& [key, value] : root.items()) {
    std::size_t used = 0;
    int id = -1;
    try {
      id = std::stoi(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || id < 0) fields.Fail(key, "not an image id");
    entries.emplace_back(id, &value);
  }
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return entries;
}

}  // namespace

TextImportSummary ImportTransformsJson(const fs::path& file, const fs::path& out) {
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const fs::path folder = file.parent_path();
  const nlohmann::json& frames = fields.Array(fields.Member(root, "", "frames"), "frames");
  if (frames.empty()) fields.Fail("frames", "no frames");
  const auto image_path = [&](std::size_t i) {
    return folder / fields.String(fields.Member(frames[i], Field("frames", i), "file_path"), Field(Field("frames", i), "file_path"));
  };
  bool root_has_camera = false;
  const Camera shared = TransformsCamera(fields, root, "", nullptr, image_path(0), &root_has_camera);
  // applied_scale, then applied_transform (a 3x4 or 4x4 world' = A world) were applied to the
  // original poses, in that order of undoing: divide the translation, then apply A^-1.
  double scale = 1;
  if (const nlohmann::json* value = fields.OptionalMember(root, "", "applied_scale")) scale = fields.PositiveNumber(*value, "applied_scale");
  Rigid3d applied;
  if (const nlohmann::json* value = fields.OptionalMember(root, "", "applied_transform")) {
    const nlohmann::json& rows = fields.Array(*value, "applied_transform");
    if (rows.size() != 3 && rows.size() != 4) fields.Fail("applied_transform", "expected 3 or 4 rows");
    nlohmann::json square = rows;
    if (rows.size() == 3) square.push_back({0, 0, 0, 1});
    applied = fields.Rigid(square, "applied_transform");
  }
  const Rigid3d original_from_applied = applied.Inverse();
  const Eigen::Quaterniond gl_from_cv(Eigen::Vector4d(1, 0, 0, 0));  // diag(1, -1, -1): 180 deg about x
  TextImportSummary summary;
  summary.note = "OpenGL axes to OpenCV";
  if (scale != 1) summary.note += ", applied_scale " + std::to_string(scale) + " undone";
  if (root.contains("applied_transform")) summary.note += ", applied_transform undone";
  WriteCaptureFolder(out, [&](const fs::path& staging) {
    Capture capture;
    capture.camera = shared;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::string at = Field("frames", i);
      CaptureFrame frame;
      frame.image = CopyImage(image_path(i), staging, i, file.string() + ": " + at);
      Rigid3d world_from_gl = fields.Rigid(fields.Member(frames[i], at, "transform_matrix"), Field(at, "transform_matrix"));
      world_from_gl.translation /= scale;
      frame.world_from_camera = original_from_applied * world_from_gl * Rigid3d(gl_from_cv, Eigen::Vector3d::Zero());
      bool own = false;
      frame.camera = TransformsCamera(fields, frames[i], at, &shared, {}, &own);
      frame.has_own_camera = own;
      if (!own && !root_has_camera) fields.Fail(at, "no intrinsics (fl_x ... at the top or in the frame)");
      std::string why;
      if (!frame.camera.Check(&why)) fields.Fail(at, "camera: " + why);
      capture.frames.push_back(std::move(frame));
    }
    if (!root_has_camera) capture.camera = capture.frames[0].camera;
    return capture;
  });
  summary.frames = frames.size();
  return summary;
}

bool TumImportOptions::Check(std::string* why) const {
  if (!(max_time_difference_s > 0)) { *why = "max_time_difference_s must be > 0"; return false; }
  Camera sized = camera;
  if (sized.width == 0 && sized.height == 0) sized.width = sized.height = 1;
  if (!sized.Check(why)) { *why = "camera: " + *why; return false; }
  return true;
}

TextImportSummary ImportTumRgbd(const fs::path& folder, const TumImportOptions& options, const fs::path& out) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("TUM import options: " + why);
  const fs::path rgb_file = folder / "rgb.txt", truth_file = folder / "groundtruth.txt";
  struct Image {
    RosTimeNs stamp_ns;
    std::string file;
    std::string text_stamp;
  };
  std::vector<Image> images;
  for (const auto& [line, row] : ReadTable(rgb_file)) {
    const std::string where = rgb_file.string() + ": line " + std::to_string(line);
    if (row.size() != 2) throw std::runtime_error(where + ": expected 'timestamp filename'");
    images.push_back({ParseStamp(row[0], where), row[1], row[0]});
  }
  if (images.empty()) throw std::runtime_error(rgb_file.string() + ": no images");
  TfBuffer trajectory;
  std::vector<RosTimeNs> pose_stamps;
  for (const auto& [line, row] : ReadTable(truth_file)) {
    const std::string where = truth_file.string() + ": line " + std::to_string(line);
    if (row.size() != 8) throw std::runtime_error(where + ": expected 'timestamp tx ty tz qx qy qz qw'");
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = ParseNumber(row[i + 1], where);
    const Eigen::Quaterniond rotation(v[6], v[3], v[4], v[5]);
    if (std::abs(rotation.norm() - 1) > 1e-3) throw std::runtime_error(where + ": the quaternion is not of unit length");
    RosTransform sample;
    sample.header = {ParseStamp(row[0], where), "world"};
    sample.child_frame_id = "camera";
    sample.parent_from_child = Rigid3d(rotation, Eigen::Vector3d(v[0], v[1], v[2]));
    trajectory.Add(sample, false);
    pose_stamps.push_back(sample.header.stamp_ns);
  }
  if (pose_stamps.empty()) throw std::runtime_error(truth_file.string() + ": no poses");
  std::sort(pose_stamps.begin(), pose_stamps.end());
  const RosTimeNs limit_ns = static_cast<RosTimeNs>(std::llround(options.max_time_difference_s * 1e9));
  struct Kept {
    const Image* image;
    Rigid3d pose;
  };
  std::vector<Kept> kept;
  TextImportSummary summary;
  for (const Image& image : images) {
    const auto after = std::lower_bound(pose_stamps.begin(), pose_stamps.end(), image.stamp_ns);
    RosTimeNs nearest = std::numeric_limits<RosTimeNs>::max();
    if (after != pose_stamps.end()) nearest = *after - image.stamp_ns;
    if (after != pose_stamps.begin()) nearest = std::min(nearest, image.stamp_ns - *(after - 1));
    if (nearest > limit_ns) {
      ++summary.skipped;
      continue;
    }
    // Interpolated when a pose brackets the image on each side within the limit, else the nearest.
    const bool bracketed = after != pose_stamps.end() && after != pose_stamps.begin() && *after - image.stamp_ns <= limit_ns &&
                           image.stamp_ns - *(after - 1) <= limit_ns;
    RosTimeNs at = image.stamp_ns;
    if (!bracketed) {
      at = (after != pose_stamps.end() && *after - image.stamp_ns == nearest) ? *after : *(after - 1);
    }
    kept.push_back({&image, trajectory.Lookup("world", "camera", at).target_from_source});
  }
  if (kept.size() < 2) {
    throw std::runtime_error(folder.string() + ": only " + std::to_string(kept.size()) + " images have a pose within " +
                             std::to_string(options.max_time_difference_s) + " s in groundtruth.txt");
  }
  WriteCaptureFolder(out, [&](const fs::path& staging) {
    Capture capture;
    capture.camera = options.camera;
    if (capture.camera.width == 0) {
      const cv::Size size = ImageSize(folder / kept[0].image->file);
      capture.camera.width = size.width;
      capture.camera.height = size.height;
    }
    for (std::size_t j = 0; j < kept.size(); ++j) {
      CaptureFrame frame;
      frame.image = CopyImage(folder / kept[j].image->file, staging, j, rgb_file.string() + ": " + kept[j].image->text_stamp);
      frame.world_from_camera = kept[j].pose;
      frame.camera = capture.camera;
      frame.stamp_s = static_cast<double>(kept[j].image->stamp_ns) * 1e-9;
      capture.frames.push_back(std::move(frame));
    }
    return capture;
  });
  summary.frames = kept.size();
  return summary;
}

TextImportSummary ImportBopScene(const fs::path& scene, const fs::path& models_folder, const fs::path& out) {
  const fs::path models = models_folder.empty() ? (scene / ".." / ".." / "models").lexically_normal() : models_folder;
  const fs::path camera_file = scene / "scene_camera.json";
  const JsonFields camera_fields(camera_file);
  const nlohmann::json cameras_json = ReadJsonFile(camera_file);
  struct View {
    int id;
    Camera camera;
    Rigid3d world_from_camera;
    fs::path image;
  };
  std::vector<View> views;
  for (const auto& [id, entry] : ById(camera_fields, cameras_json)) {
    const std::string at = std::to_string(id);
    View view{id, {}, {}, {}};
    const Eigen::Matrix3d k = Matrix3(camera_fields, camera_fields.Member(*entry, at, "cam_K"), Field(at, "cam_K"));
    if (!entry->contains("cam_R_w2c") || !entry->contains("cam_t_w2c")) {
      camera_fields.Fail(at, "no camera pose (cam_R_w2c, cam_t_w2c): this BOP scene has no world frame to import");
    }
    const Rigid3d camera_from_world =
        RigidFromRt(camera_fields, Matrix3(camera_fields, (*entry)["cam_R_w2c"], Field(at, "cam_R_w2c")),
                    Vector3(camera_fields, (*entry)["cam_t_w2c"], Field(at, "cam_t_w2c")) * bop::kMetresPerMillimetre, Field(at, "cam_R_w2c"));
    view.world_from_camera = camera_from_world.Inverse();
    const std::string name = bop::Id6(id);
    for (const char* folder : {"rgb", "gray"}) {
      for (const char* extension : {".png", ".jpg", ".tif"}) {
        const fs::path candidate = scene / folder / (name + extension);
        if (view.image.empty() && fs::is_regular_file(candidate)) view.image = candidate;
      }
    }
    if (view.image.empty()) camera_fields.Fail(at, "no image rgb/" + name + ".png (or .jpg, gray/)");
    const cv::Size size = ImageSize(view.image);
    view.camera.width = size.width;
    view.camera.height = size.height;
    view.camera.fx = k(0, 0);
    view.camera.fy = k(1, 1);
    view.camera.cx = k(0, 2);
    view.camera.cy = k(1, 2);
    std::string why;
    if (!view.camera.Check(&why)) camera_fields.Fail(Field(at, "cam_K"), why);
    views.push_back(std::move(view));
  }
  if (views.size() < 2) camera_fields.Fail("", "fewer than 2 images");

  // The models: models_info.json names each object id; its PLY (and the texture its header names).
  const fs::path info_file = models / "models_info.json";
  const JsonFields info_fields(info_file);
  const nlohmann::json info_json = ReadJsonFile(info_file);
  struct Model {
    int id;
    fs::path ply;
    Symmetry symmetry;
  };
  std::vector<Model> model_list;
  std::string note;
  for (const auto& [id, entry] : ById(info_fields, info_json)) {
    const std::string at = std::to_string(id);
    Model model{id, models / bop::ModelFileName(id), Symmetry::kNone};
    if (!fs::is_regular_file(model.ply)) info_fields.Fail(at, model.ply.string() + " not found");
    if (const nlohmann::json* continuous = info_fields.OptionalMember(*entry, at, "symmetries_continuous")) {
      for (std::size_t s = 0; s < info_fields.Array(*continuous, Field(at, "symmetries_continuous")).size(); ++s) {
        const std::string sat = Field(Field(at, "symmetries_continuous"), s);
        const Eigen::Vector3d axis = info_fields.Vector3(info_fields.Member((*continuous)[s], sat, "axis"), Field(sat, "axis"));
        const Eigen::Vector3d offset = info_fields.Vector3(info_fields.Member((*continuous)[s], sat, "offset"), Field(sat, "offset"));
        if (axis.normalized().cwiseAbs().isApprox(Eigen::Vector3d::UnitZ(), 1e-6) && offset.head<2>().norm() < 1e-6) {
          model.symmetry = Symmetry::kCylindrical;
        } else {
          note += (note.empty() ? "" : "; ") + std::string("obj ") + at + ": continuous symmetry not about the model z axis, kept as none";
        }
      }
    }
    model_list.push_back(std::move(model));
  }

  // The placed objects: scene_gt.json's poses in their first image, moved into the world.
  GroundTruth truth;
  const fs::path gt_file = scene / "scene_gt.json";
  const bool has_truth = fs::is_regular_file(gt_file);
  if (has_truth) {
    const JsonFields gt_fields(gt_file);
    const nlohmann::json gt_json = ReadJsonFile(gt_file);
    std::map<int, const View*> view_of_id;
    for (const View& view : views) view_of_id[view.id] = &view;
    std::set<int> placed;
    for (const auto& [id, list] : ById(gt_fields, gt_json)) {
      std::set<int> in_image;
      const auto view = view_of_id.find(id);
      if (view == view_of_id.end()) gt_fields.Fail(std::to_string(id), "an image id that scene_camera.json lacks");
      for (std::size_t k = 0; k < gt_fields.Array(*list, std::to_string(id)).size(); ++k) {
        const std::string at = Field(std::to_string(id), k);
        const int obj_id = gt_fields.Integer(gt_fields.Member((*list)[k], at, "obj_id"), Field(at, "obj_id"));
        const Rigid3d camera_from_model =
            RigidFromRt(gt_fields, Matrix3(gt_fields, gt_fields.Member((*list)[k], at, "cam_R_m2c"), Field(at, "cam_R_m2c")),
                        Vector3(gt_fields, gt_fields.Member((*list)[k], at, "cam_t_m2c"), Field(at, "cam_t_m2c")) * bop::kMetresPerMillimetre,
                        Field(at, "cam_R_m2c"));
        if (std::none_of(model_list.begin(), model_list.end(), [&](const Model& m) { return m.id == obj_id; })) {
          gt_fields.Fail(Field(at, "obj_id"), std::to_string(obj_id) + " is not in " + info_file.string());
        }
        if (!in_image.insert(obj_id).second) {
          gt_fields.Fail(Field(at, "obj_id"), "a second instance of object " + std::to_string(obj_id) + " (known objects are unique in a capture)");
        }
        if (!placed.insert(obj_id).second) continue;  // each object's pose from the first image that lists it
        truth.objects.push_back({bop::ObjectName(obj_id), view->second->world_from_camera * camera_from_model, 0});
      }
    }
    // A scene with its truth brings the objects placed in it, not every model of the dataset.
    std::erase_if(model_list, [&](const Model& model) { return placed.count(model.id) == 0; });
  }

  TextImportSummary summary;
  WriteCaptureFolder(out, [&](const fs::path& staging) {
    Capture capture;
    capture.camera = views[0].camera;
    for (std::size_t j = 0; j < views.size(); ++j) {
      CaptureFrame frame;
      // Named by its BOP image id, so that export-bop and BOP results refer to the same images.
      frame.image = CopyImage(views[j].image, staging, static_cast<std::size_t>(views[j].id), camera_file.string() + ": " + std::to_string(views[j].id));
      frame.world_from_camera = views[j].world_from_camera;
      frame.camera = views[j].camera;
      frame.has_own_camera = !(views[j].camera == capture.camera);
      capture.frames.push_back(std::move(frame));
      truth.world_from_camera.push_back(views[j].world_from_camera);
    }
    fs::create_directories(staging / "models");
    for (const Model& model : model_list) {
      KnownObject object;
      object.name = bop::ObjectName(model.id);
      object.mesh = "models/" + model.ply.filename().string();
      object.mesh_scale = bop::kMetresPerMillimetre;
      object.symmetry = model.symmetry;
      fs::copy_file(model.ply, staging / object.mesh);
      // A textured BOP model names its texture in a header comment ("comment TextureFile x.png").
      std::ifstream header(model.ply, std::ios::binary);
      for (std::string line; std::getline(header, line) && line.rfind("end_header", 0) != 0;) {
        const std::string key = "comment TextureFile ";
        if (line.rfind(key, 0) != 0) continue;
        std::string texture = line.substr(key.size());
        while (!texture.empty() && (texture.back() == '\r' || texture.back() == ' ')) texture.pop_back();
        if (fs::is_regular_file(models / texture) && !fs::exists(staging / "models" / texture)) {
          fs::copy_file(models / texture, staging / "models" / texture);
        }
      }
      capture.objects.push_back(std::move(object));
    }
    if (has_truth) WriteGroundTruth(truth, staging / "groundtruth.json");
    return capture;
  });
  summary.frames = views.size();
  summary.objects = model_list.size();
  summary.placed_objects = truth.objects.size();
  summary.note = note;
  return summary;
}

}  // namespace mvf
