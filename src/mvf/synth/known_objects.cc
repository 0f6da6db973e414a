#include "mvf/synth/known_objects.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mvf/io/mesh_io.h"
#include "mvf/synth/texture.h"

namespace mvf {

namespace {

// Sizes (m) around DOPE's cracker, gelatin and pudding boxes.
Eigen::Vector3d RandomBoxSize(Rng& rng) {
  static const Eigen::Vector3d kSizes[] = {{0.16, 0.21, 0.07}, {0.09, 0.073, 0.03}, {0.11, 0.089, 0.035},
                                           {0.10, 0.14, 0.05}};
  return kSizes[rng.UniformInt(0, 3)] * rng.Uniform(0.9, 1.1);
}

// A saturated, mid-bright colour, as plastic and painted cardboard have.
Eigen::Vector3f RandomPlainColour(Rng& rng) {
  const Eigen::Vector3d hsv(rng.Uniform(0, 180), rng.Uniform(120, 230), rng.Uniform(110, 220));
  cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(hsv.x(), hsv.y(), hsv.z()));
  cv::cvtColor(pixel, pixel, cv::COLOR_HSV2RGB);
  const cv::Vec3b rgb = pixel.at<cv::Vec3b>(0, 0);
  return Eigen::Vector3f(rgb[0], rgb[1], rgb[2]) / 255.0f;
}

}  // namespace

KnownModel MakeGroceryBox(const std::string& name, Rng& rng) {
  const Eigen::Vector3d size = RandomBoxSize(rng);
  KnownModel model;
  model.name = name;
  model.mesh = MakeBoxMesh(size);
  // One label per face of the 3x2 atlas.
  constexpr int kCell = 256;
  cv::Mat atlas(2 * kCell, 3 * kCell, CV_8UC3);
  for (int face = 0; face < 6; ++face) {
    const cv::Mat label = MakeLabelTexture(kCell, /*rotationally_symmetric=*/false, rng);
    // Row 0 of the atlas image is v = 1 (top); faces 0-2 sit at v in [0.5, 1].
    label.copyTo(atlas(cv::Rect((face % 3) * kCell, face < 3 ? 0 : kCell, kCell, kCell)));
  }
  model.mesh.materials[0].texture = atlas;
  return model;
}

KnownModel MakeCan(const std::string& name, Rng& rng) {
  KnownModel model;
  model.name = name;
  const double radius = rng.Uniform(0.03, 0.042), height = rng.Uniform(0.09, 0.125);
  model.mesh = MakeCylinderMesh(radius, height, 64);
  const bool symmetric = rng.Bernoulli(0.5);
  model.mesh.materials[0].texture = MakeLabelTexture(512, symmetric, rng);
  model.symmetry = symmetric ? Symmetry::kCylindrical : Symmetry::kNone;
  return model;
}

std::vector<Eigen::Vector2d> BottleProfile(double radius, Rng& rng) {
  const double body = rng.Uniform(0.1, 0.15);
  const double neck = rng.Uniform(0.3, 0.45) * radius, shoulder = rng.Uniform(0.025, 0.04);
  std::vector<Eigen::Vector2d> profile = {{radius, 0.0}, {radius, body}};
  // The shoulder: a quarter ellipse from the body's radius down to the neck's.
  for (int k = 1; k <= 6; ++k) {
    const double t = 0.5 * M_PI * k / 6;
    profile.push_back({neck + (radius - neck) * std::cos(t), body + shoulder * std::sin(t)});
  }
  profile.push_back({neck, body + shoulder + rng.Uniform(0.02, 0.035)});
  const double half = 0.5 * profile.back().y();
  for (Eigen::Vector2d& p : profile) p.y() -= half;  // centred on its bounding box
  return profile;
}

KnownModel MakeBottle(const std::string& name, Rng& rng) {
  KnownModel model;
  model.name = name;
  const double radius = rng.Uniform(0.028, 0.04);
  model.mesh = MakeRevolvedMesh(BottleProfile(radius, rng), 64);
  model.mesh.materials[0].diffuse = RandomPlainColour(rng);
  model.symmetry = Symmetry::kCylindrical;
  return model;
}

KnownModel MakePlainBox(const std::string& name, Rng& rng) {
  KnownModel model;
  model.name = name;
  model.mesh = MakeBoxMesh(RandomBoxSize(rng));
  model.mesh.materials[0].diffuse = RandomPlainColour(rng);
  return model;
}

KnownModel MakeNearSizeTwin(const KnownModel& box, Rng& rng) {
  KnownModel twin = box;
  twin.name = box.name + "Large";
  twin.copies = 0;
  Eigen::Vector3d size = box.mesh.BoundingBox().sizes();
  int longest = 0;
  size.maxCoeff(&longest);
  size[longest] *= rng.Uniform(1.1, 1.15);
  twin.mesh = MakeBoxMesh(size);
  twin.mesh.materials = box.mesh.materials;
  return twin;
}

KnownModel LoadKnownModel(const std::filesystem::path& path, double scale, const std::string& name,
                          Symmetry symmetry) {
  KnownModel model;
  model.name = name;
  model.mesh = ReadMesh(path);
  model.mesh.Scale(scale);
  model.symmetry = symmetry;
  model.source = path;
  model.source_scale = scale;
  return model;
}

}  // namespace mvf
