#include "mvf/objects/object_model.h"

#include <cmath>

#include "mvf/io/mesh_io.h"

namespace mvf {

std::vector<Eigen::Quaterniond> ObjectModel::SymmetryRotations(int steps) const {
  std::vector<Eigen::Quaterniond> rotations = {Eigen::Quaterniond::Identity()};
  if (symmetry == Symmetry::kCylindrical) {
    for (int i = 1; i < steps; ++i) {
      rotations.emplace_back(Eigen::AngleAxisd(2 * M_PI * i / steps, Eigen::Vector3d::UnitZ()));
    }
  }
  return rotations;
}

ObjectModel MakeObjectModel(std::string name, TriangleMesh mesh_in_metres, Symmetry symmetry,
                            const std::optional<Eigen::AlignedBox3d>& cuboid) {
  ObjectModel model;
  model.name = std::move(name);
  model.cuboid = cuboid ? *cuboid : mesh_in_metres.BoundingBox();
  model.mesh = std::move(mesh_in_metres);
  model.symmetry = symmetry;
  model.keypoints = CuboidKeypoints(model.cuboid);
  return model;
}

std::vector<ObjectModel> LoadObjectModels(const Capture& capture) {
  std::vector<ObjectModel> models;
  for (std::size_t i = 0; i < capture.objects.size(); ++i) {
    const KnownObject& object = capture.objects[i];
    TriangleMesh mesh = ReadMesh(capture.MeshPath(i));
    mesh.Scale(object.mesh_scale);
    models.push_back(MakeObjectModel(object.name, std::move(mesh), object.symmetry, object.cuboid));
  }
  return models;
}

}  // namespace mvf
