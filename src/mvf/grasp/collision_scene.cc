#include "mvf/grasp/collision_scene.h"

#include <cmath>
#include <unordered_map>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include "mvf/util/check.h"

namespace mvf {
namespace {

fcl::Transform3d ToFcl(const Rigid3d& pose) {
  fcl::Transform3d transform = fcl::Transform3d::Identity();
  transform.linear() = pose.RotationMatrix();
  transform.translation() = pose.translation;
  return transform;
}

bool Collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request;  // one contact is enough: only whether they touch
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

}  // namespace

struct CollisionScene::Bodies {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;  // poses set once, AABBs computed
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometries;  // each object's
};

CollisionScene::CollisionScene() : bodies_(std::make_unique<Bodies>()) {}
CollisionScene::~CollisionScene() = default;
CollisionScene::CollisionScene(CollisionScene&&) noexcept = default;
CollisionScene& CollisionScene::operator=(CollisionScene&&) noexcept = default;

std::size_t CollisionScene::size() const { return bodies_->objects.size(); }

int CollisionScene::AddObject(std::shared_ptr<fcl::CollisionGeometryd> geometry, const Rigid3d& pose) {
  auto object = std::make_unique<fcl::CollisionObjectd>(geometry, ToFcl(pose));
  object->computeAABB();
  bodies_->objects.push_back(std::move(object));
  bodies_->geometries.push_back(std::move(geometry));
  return static_cast<int>(bodies_->objects.size()) - 1;
}

int CollisionScene::AddPrimitive(const Primitive& solid) {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  if (solid.type == Primitive::Type::kCuboid) {
    geometry = std::make_shared<fcl::Boxd>(solid.size.x(), solid.size.y(), solid.size.z());
  } else {
    geometry = std::make_shared<fcl::Cylinderd>(solid.radius(), solid.height());
  }
  return AddObject(std::move(geometry), solid.world_from_shape);
}

int CollisionScene::AddMesh(const TriangleMesh& mesh, const Rigid3d& world_from_mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) vertices.push_back(v.cast<double>());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  return AddObject(std::move(model), world_from_mesh);
}

int CollisionScene::AddHalfspaceBelow(const Eigen::Vector4d& plane) {
  // FCL's half-space is {x : n.x <= d}.
  return AddObject(std::make_shared<fcl::Halfspaced>(plane.head<3>(), -plane[3]), Rigid3d());
}

int CollisionScene::AddOccupiedCells(const std::vector<Eigen::Vector3d>& points, double resolution, int min_points) {
  THROW_CHECK(resolution > 0 && min_points >= 1);
  struct KeyHash {
    std::size_t operator()(const Eigen::Vector3i& k) const {
      return static_cast<std::size_t>(k.x()) * 73856093u ^ static_cast<std::size_t>(k.y()) * 19349663u ^
             static_cast<std::size_t>(k.z()) * 83492791u;
    }
  };
  std::unordered_map<Eigen::Vector3i, int, KeyHash> counts;
  for (const Eigen::Vector3d& p : points) ++counts[(p / resolution).array().floor().cast<int>().matrix()];
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  bool any = false;
  for (const auto& [key, count] : counts) {
    if (count < min_points) continue;
    const Eigen::Vector3d centre = (key.cast<double>().array() + 0.5).matrix() * resolution;
    tree->updateNode(octomap::point3d(static_cast<float>(centre.x()), static_cast<float>(centre.y()),
                                      static_cast<float>(centre.z())),
                     true);
    any = true;
  }
  if (!any) return -1;
  return AddObject(std::make_shared<fcl::OcTreed>(tree), Rigid3d());
}

int CollisionScene::FirstHit(const Rigid3d& world_from_box, const Eigen::Vector3d& size, int ignore) const {
  fcl::CollisionObjectd box(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), ToFcl(world_from_box));
  box.computeAABB();
  for (std::size_t i = 0; i < bodies_->objects.size(); ++i) {
    if (static_cast<int>(i) == ignore) continue;
    const fcl::CollisionObjectd& body = *bodies_->objects[i];
    if (!body.getAABB().overlap(box.getAABB())) continue;
    if (Collide(box, body)) return static_cast<int>(i);
  }
  return -1;
}

bool CollisionScene::Touches(int body, const Rigid3d& world_from_body, const Rigid3d& world_from_box,
                             const Eigen::Vector3d& size) const {
  THROW_CHECK(body >= 0 && static_cast<std::size_t>(body) < bodies_->objects.size());
  const fcl::CollisionObjectd moved(bodies_->geometries[static_cast<std::size_t>(body)], ToFcl(world_from_body));
  const fcl::CollisionObjectd box(std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z()), ToFcl(world_from_box));
  return Collide(box, moved);
}

}  // namespace mvf
