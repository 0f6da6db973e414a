#include "mvf/io/colmap_text.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "mvf/io/atomic_file.h"

namespace mvf {

namespace {

// COLMAP's pixel centre convention differs from ours by half a pixel.
constexpr double kColmapPixelShift = 0.5;

struct LineError {
  const std::filesystem::path& file;
  int line;
  [[noreturn]] void operator()(const std::string& problem) const {
    throw std::runtime_error(file.string() + ": line " + std::to_string(line) + ": " + problem);
  }
};

// Non-comment lines with their 1-based numbers; keeps empty lines (images.txt needs them).
std::vector<std::pair<int, std::string>> ReadLines(const std::filesystem::path& file) {
  std::istringstream stream(ReadFileToString(file));
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  for (int number = 1; std::getline(stream, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '#') continue;
    lines.emplace_back(number, line);
  }
  return lines;
}

Camera ParseCamera(const std::string& model, int width, int height, const std::vector<double>& p,
                   const LineError& fail) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  auto need = [&](std::size_t count) {
    if (p.size() != count) {
      fail(model + " needs " + std::to_string(count) + " parameters, got " + std::to_string(p.size()));
    }
  };
  if (model == "SIMPLE_PINHOLE" || model == "SIMPLE_RADIAL" || model == "RADIAL") {
    need(model == "SIMPLE_PINHOLE" ? 3 : model == "SIMPLE_RADIAL" ? 4 : 5);
    camera.fx = camera.fy = p[0];
    camera.cx = p[1];
    camera.cy = p[2];
    if (p.size() > 3) camera.distortion[0] = p[3];
    if (p.size() > 4) camera.distortion[1] = p[4];
  } else if (model == "PINHOLE" || model == "OPENCV" || model == "FULL_OPENCV") {
    need(model == "PINHOLE" ? 4 : model == "OPENCV" ? 8 : 12);
    camera.fx = p[0];
    camera.fy = p[1];
    camera.cx = p[2];
    camera.cy = p[3];
    // FULL_OPENCV: k1 k2 p1 p2 k3 k4 k5 k6, the last three the rational model's denominator.
    for (std::size_t k = 4; k < std::min<std::size_t>(p.size(), 9); ++k) camera.distortion[k - 4] = p[k];
    if (p.size() == 12 && (p[9] != 0 || p[10] != 0 || p[11] != 0)) {
      fail("FULL_OPENCV with rational coefficients k4, k5, k6 != 0 is not read (k1 k2 p1 p2 k3 only)");
    }
  } else {
    fail("unsupported camera model " + model +
         " (supported: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)");
  }
  camera.cx -= kColmapPixelShift;
  camera.cy -= kColmapPixelShift;
  std::string why;
  if (!camera.Check(&why)) fail(why);
  return camera;
}

}  // namespace

ColmapCameraParams ToColmapCamera(const Camera& camera) {
  ColmapCameraParams colmap;
  colmap.params = {camera.fx, camera.fy, camera.cx + kColmapPixelShift, camera.cy + kColmapPixelShift};
  if (!camera.HasDistortion()) {
    colmap.model = "PINHOLE";
  } else if (camera.distortion[4] == 0.0) {
    colmap.model = "OPENCV";
    colmap.params.insert(colmap.params.end(), camera.distortion.begin(), camera.distortion.begin() + 4);
  } else {
    colmap.model = "FULL_OPENCV";
    colmap.params.insert(colmap.params.end(), camera.distortion.begin(), camera.distortion.end());
    colmap.params.insert(colmap.params.end(), {0.0, 0.0, 0.0});
  }
  return colmap;
}

ColmapModel ReadColmapText(const std::filesystem::path& folder) {
  ColmapModel model;
  const std::filesystem::path cameras_file = folder / "cameras.txt";
  const std::filesystem::path images_file = folder / "images.txt";
  for (const std::filesystem::path& file : {cameras_file, images_file}) {
    if (!std::filesystem::is_regular_file(file)) {
      throw std::runtime_error(file.string() + ": file not found (a COLMAP text model needs it)");
    }
  }
  for (const auto& [number, line] : ReadLines(cameras_file)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const LineError fail{cameras_file, number};
    std::istringstream fields(line);
    int id, width, height;
    std::string camera_model;
    if (!(fields >> id >> camera_model >> width >> height)) {
      fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    }
    std::vector<double> params;
    for (double value; fields >> value;) params.push_back(value);
    if (!fields.eof()) fail("parameters must be numbers");
    if (!model.cameras.emplace(id, ParseCamera(camera_model, width, height, params, fail)).second) {
      fail("duplicate camera id " + std::to_string(id));
    }
  }
  const std::vector<std::pair<int, std::string>> lines = ReadLines(images_file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& [number, line] = lines[i];
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const LineError fail{images_file, number};
    std::istringstream fields(line);
    ColmapImage image;
    double qw, qx, qy, qz, tx, ty, tz;
    if (!(fields >> image.image_id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> image.camera_id)) {
      fail("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    }
    std::getline(fields >> std::ws, image.name);
    if (image.name.empty()) fail("missing image NAME");
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1) > 1e-3) {
      fail("quaternion is not of unit length");
    }
    if (!std::isfinite(tx + ty + tz)) fail("translation is not finite");
    if (!model.cameras.count(image.camera_id)) {
      fail("camera id " + std::to_string(image.camera_id) + " is not in cameras.txt");
    }
    image.camera_from_world = Rigid3d(q, Eigen::Vector3d(tx, ty, tz));
    model.images.push_back(std::move(image));
    ++i;  // the POINTS2D line that follows (possibly empty)
  }
  if (model.images.empty()) throw std::runtime_error(images_file.string() + ": no images");
  const std::filesystem::path points_file = folder / "points3D.txt";
  if (!std::filesystem::is_regular_file(points_file)) return model;
  std::vector<int> image_ids;
  for (const ColmapImage& image : model.images) image_ids.push_back(image.image_id);
  std::sort(image_ids.begin(), image_ids.end());
  for (const auto& [number, line] : ReadLines(points_file)) {
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const LineError fail{points_file, number};
    std::istringstream fields(line);
    long long id;
    int r, g, b;
    double error;
    ColmapPoint point;
    if (!(fields >> id >> point.position.x() >> point.position.y() >> point.position.z() >> r >> g >> b >> error)) {
      fail("expected POINT3D_ID X Y Z R G B ERROR TRACK[]");
    }
    if (!point.position.allFinite()) fail("position is not finite");
    for (int image_id, point2d; fields >> image_id >> point2d;) {
      if (!std::binary_search(image_ids.begin(), image_ids.end(), image_id)) {
        fail("image id " + std::to_string(image_id) + " is not in images.txt");
      }
      if (std::find(point.image_ids.begin(), point.image_ids.end(), image_id) == point.image_ids.end()) {
        point.image_ids.push_back(image_id);
      }
    }
    if (!fields.eof()) fail("track entries must be IMAGE_ID POINT2D_IDX pairs of integers");
    model.points.push_back(std::move(point));
  }
  return model;
}

void WriteColmapText(const ColmapModel& model, const std::filesystem::path& folder) {
  std::ostringstream cameras;
  cameras << std::setprecision(17);
  cameras << "# Camera list with one line of data per camera:\n"
             "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
             "# Number of cameras: " << model.cameras.size() << "\n";
  for (const auto& [id, camera] : model.cameras) {
    const ColmapCameraParams colmap = ToColmapCamera(camera);
    cameras << id << " " << colmap.model << " " << camera.width << " " << camera.height;
    for (const double value : colmap.params) cameras << " " << value;
    cameras << "\n";
  }
  std::ostringstream images;
  images << std::setprecision(17);
  images << "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: " << model.images.size() << "\n";
  for (const ColmapImage& image : model.images) {
    const Eigen::Quaterniond& q = image.camera_from_world.rotation;
    const Eigen::Vector3d& t = image.camera_from_world.translation;
    images << image.image_id << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " "
           << t.x() << " " << t.y() << " " << t.z() << " " << image.camera_id << " " << image.name
           << "\n\n";
  }
  WriteFileAtomically(folder / "cameras.txt", cameras.str());
  WriteFileAtomically(folder / "images.txt", images.str());
  WriteFileAtomically(folder / "points3D.txt",
                      "# 3D point list with one line of data per point:\n"
                      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n");
}

ColmapModel ColmapModelFromFrames(const std::vector<CaptureFrame>& frames) {
  ColmapModel model;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    int camera_id = 0;
    for (const auto& [id, camera] : model.cameras) {
      if (camera == frames[i].camera) camera_id = id;
    }
    if (camera_id == 0) {
      camera_id = static_cast<int>(model.cameras.size()) + 1;
      model.cameras.emplace(camera_id, frames[i].camera);
    }
    model.images.push_back({static_cast<int>(i) + 1, camera_id, frames[i].image,
                            frames[i].world_from_camera.Inverse()});
  }
  return model;
}

Capture CaptureFromColmap(const ColmapModel& model, const std::filesystem::path& capture_folder,
                          const std::filesystem::path& image_prefix) {
  std::vector<const ColmapImage*> images;
  for (const ColmapImage& image : model.images) images.push_back(&image);
  std::sort(images.begin(), images.end(),
            [](const ColmapImage* a, const ColmapImage* b) { return a->name < b->name; });
  std::map<int, int> uses;
  for (const ColmapImage* image : images) ++uses[image->camera_id];
  const int shared_id =
      std::max_element(uses.begin(), uses.end(), [](const auto& a, const auto& b) {
        return a.second < b.second;
      })->first;
  Capture capture;
  capture.folder = capture_folder;
  capture.camera = model.cameras.at(shared_id);
  for (const ColmapImage* image : images) {
    CaptureFrame frame;
    frame.image = (image_prefix / image->name).generic_string();
    frame.world_from_camera = image->camera_from_world.Inverse();
    frame.camera = model.cameras.at(image->camera_id);
    frame.has_own_camera = image->camera_id != shared_id;
    capture.frames.push_back(std::move(frame));
  }
  return capture;
}

}  // namespace mvf
