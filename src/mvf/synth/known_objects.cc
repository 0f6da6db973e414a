#include "mvf/synth/known_objects.h"

#include "mvf/io/mesh_io.h"
#include "mvf/synth/texture.h"

namespace mvf {

KnownModel MakeGroceryBox(const std::string& name, Rng& rng) {
  // Sizes (m) around DOPE's cracker, gelatin and pudding boxes.
  static const Eigen::Vector3d kSizes[] = {{0.16, 0.21, 0.07}, {0.09, 0.073, 0.03}, {0.11, 0.089, 0.035},
                                           {0.10, 0.14, 0.05}};
  const Eigen::Vector3d size = kSizes[rng.UniformInt(0, 3)] * rng.Uniform(0.9, 1.1);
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
