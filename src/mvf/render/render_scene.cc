#include "mvf/render/render_scene.h"

#include <stdexcept>

#include <embree3/rtcore.h>

#include "mvf/util/check.h"

namespace mvf {

namespace {
// Embree ray masks: camera rays see every geometry, shadow rays only the shadow casters.
constexpr unsigned kCameraRayMask = 0x1;
constexpr unsigned kShadowRayMask = 0x2;
}  // namespace

struct RenderScene::Handles {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

RenderScene::RenderScene() : handles_(std::make_unique<Handles>()) {
  handles_->device = rtcNewDevice(nullptr);
  if (!handles_->device) throw std::runtime_error("Embree: cannot create a device");
  handles_->scene = rtcNewScene(handles_->device);
  rtcSetSceneBuildQuality(handles_->scene, RTC_BUILD_QUALITY_HIGH);
  // Watertight traversal: without it rays can slip between the long thin triangles of a finely
  // tessellated cylinder and hit its inside.
  rtcSetSceneFlags(handles_->scene, RTC_SCENE_FLAG_ROBUST);
}

RenderScene::~RenderScene() {
  if (handles_->scene) rtcReleaseScene(handles_->scene);
  if (handles_->device) rtcReleaseDevice(handles_->device);
}

void RenderScene::AddMesh(TriangleMesh mesh, RenderLabels labels) {
  THROW_CHECK_MSG(!committed_, << "AddMesh after Commit");
  THROW_CHECK(!mesh.triangles.empty());
  RTCGeometry geometry = rtcNewGeometry(handles_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = mesh.vertices[i][k];
  }
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  }
  rtcSetGeometryMask(geometry, labels.casts_shadows ? kCameraRayMask | kShadowRayMask : kCameraRayMask);
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(handles_->scene, geometry);
  rtcReleaseGeometry(geometry);
  CHECK(id == meshes_.size());
  meshes_.push_back(std::move(mesh));
  labels_.push_back(labels);
}

void RenderScene::Commit() {
  rtcCommitScene(handles_->scene);
  committed_ = true;
}

std::optional<RenderScene::Hit> RenderScene::Intersect(const Eigen::Vector3f& origin,
                                                       const Eigen::Vector3f& direction, float near,
                                                       float far) const {
  THROW_CHECK(committed_);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit ray_hit;
  ray_hit.ray.org_x = origin.x();
  ray_hit.ray.org_y = origin.y();
  ray_hit.ray.org_z = origin.z();
  ray_hit.ray.dir_x = direction.x();
  ray_hit.ray.dir_y = direction.y();
  ray_hit.ray.dir_z = direction.z();
  ray_hit.ray.tnear = near;
  ray_hit.ray.tfar = far;
  ray_hit.ray.mask = kCameraRayMask;
  ray_hit.ray.flags = 0;
  ray_hit.ray.time = 0;
  ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(handles_->scene, &context, &ray_hit);
  if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return Hit{ray_hit.ray.tfar, ray_hit.hit.geomID, ray_hit.hit.primID, ray_hit.hit.u, ray_hit.hit.v,
             Eigen::Vector3f(ray_hit.hit.Ng_x, ray_hit.hit.Ng_y, ray_hit.hit.Ng_z)};
}

bool RenderScene::Occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                           float near, float far) const {
  THROW_CHECK(committed_);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = origin.x();
  ray.org_y = origin.y();
  ray.org_z = origin.z();
  ray.dir_x = direction.x();
  ray.dir_y = direction.y();
  ray.dir_z = direction.z();
  ray.tnear = near;
  ray.tfar = far;
  ray.mask = kShadowRayMask;
  ray.flags = 0;
  ray.time = 0;
  rtcOccluded1(handles_->scene, &context, &ray);
  return ray.tfar < 0;  // Embree sets tfar to -inf on a hit
}

}  // namespace mvf
