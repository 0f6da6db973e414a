#include "mvf/objects/object_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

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

Primitive ObjectModel::CuboidSolid(const Rigid3d& world_from_object) const {
  // A flat mesh has a zero extent, which a solid may not have.
  return Primitive::Cuboid(world_from_object * Rigid3d(Eigen::Quaterniond::Identity(), cuboid.center()),
                           cuboid.sizes().cwiseMax(1e-9));
}

const ObjectModel* FindObjectModel(const std::vector<ObjectModel>& models, const std::string& name) {
  const auto it = std::find_if(models.begin(), models.end(), [&](const ObjectModel& m) { return m.name == name; });
  return it == models.end() ? nullptr : &*it;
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

std::vector<PoseEvalModel> MakePoseEvalModels(const std::vector<ObjectModel>& models, double spacing, Rng& rng) {
  std::vector<PoseEvalModel> eval_models;
  for (const ObjectModel& model : models) {
    PoseEvalModel m{model.name, {}, model.symmetry == Symmetry::kCylindrical};
    for (const Eigen::Vector3f& p : SampleSurface(model.mesh, spacing, rng).points) m.points.push_back(p.cast<double>());
    eval_models.push_back(std::move(m));
  }
  return eval_models;
}

std::vector<ObjectModel> LoadObjectModels(const Capture& capture) {
  // Meshes load in parallel (a scanned model with its texture takes a fraction of a second); the
  // first failure in capture order is the one reported.
  std::vector<std::optional<ObjectModel>> models(capture.objects.size());
  std::vector<std::string> errors(capture.objects.size());
  tbb::parallel_for(std::size_t{0}, capture.objects.size(), [&](std::size_t i) {
    const KnownObject& object = capture.objects[i];
    try {
      TriangleMesh mesh = ReadMesh(capture.MeshPath(i));
      mesh.Scale(object.mesh_scale);
      models[i] = MakeObjectModel(object.name, std::move(mesh), object.symmetry, object.cuboid);
    } catch (const std::runtime_error& error) {
      errors[i] = error.what();
    }
  });
  std::vector<ObjectModel> loaded;
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (!errors[i].empty()) throw std::runtime_error(errors[i]);
    loaded.push_back(std::move(*models[i]));
  }
  return loaded;
}

}  // namespace mvf
