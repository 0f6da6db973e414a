#include "mvf/synth/primitive_scene.h"

#include <cmath>

#include "mvf/geometry/mesh.h"

namespace mvf {

TablePlane SceneTable(const PrimitiveScene& scene) {
  TablePlane table;
  table.plane = Eigen::Vector4d(0, 0, 1, -scene.table_height);
  table.world_from_table = Rigid3d({1, 0, 0, 0}, {0, 0, scene.table_height});
  const double h = scene.table_half_size;
  table.hull = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  return table;
}

PointCloud SampleScene(const PrimitiveScene& scene, double spacing, double noise_sigma, Rng& rng) {
  PointCloud cloud;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    cloud.points.push_back((p + rng.NormalVector3(noise_sigma)).cast<float>());
    cloud.normals.push_back(n.cast<float>());
  };
  const int steps = static_cast<int>(2 * scene.table_half_size / spacing);
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; j <= steps; ++j) {
      const Eigen::Vector3d p(-scene.table_half_size + i * spacing, -scene.table_half_size + j * spacing,
                              scene.table_height);
      bool covered = false;
      for (const Primitive& object : scene.objects) covered |= object.Contains(p + Eigen::Vector3d(0, 0, 1e-4));
      if (!covered) add(p, Eigen::Vector3d::UnitZ());
    }
  }
  for (const Primitive& object : scene.objects) {
    const SurfaceSamples samples = SampleSurface(object.ToMesh(), spacing, rng);
    for (std::size_t k = 0; k < samples.points.size(); ++k) {
      const Eigen::Vector3d p = samples.points[k].cast<double>();
      if (p.z() < scene.table_height + 1e-4) continue;  // resting face
      add(p, samples.normals[k].cast<double>());
    }
  }
  return cloud;
}

cv::Mat RenderSceneDepth(const PrimitiveScene& scene, const Camera& camera, const Rigid3d& world_from_camera) {
  cv::Mat depth(camera.height, camera.width, CV_32F, cv::Scalar(0));
  const Eigen::Matrix3d rotation = world_from_camera.RotationMatrix();
  const Eigen::Vector3d origin = world_from_camera.translation;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray = rotation * camera.PixelToRay(Eigen::Vector2d(u, v));  // unit z in the camera
      double best = INFINITY;
      for (const Primitive& object : scene.objects) {
        if (const std::optional<double> t = object.IntersectRay(origin, ray)) best = std::min(best, *t);
      }
      if (ray.z() < 0) {
        const double t = (scene.table_height - origin.z()) / ray.z();
        const Eigen::Vector3d p = origin + t * ray;
        if (t > 0 && std::abs(p.x()) <= scene.table_half_size && std::abs(p.y()) <= scene.table_half_size) {
          best = std::min(best, t);
        }
      }
      if (std::isfinite(best)) depth.at<float>(v, u) = static_cast<float>(best);
    }
  }
  return depth;
}

std::vector<Rigid3d> CirclePoses(const PrimitiveScene& scene, int count, double radius, double height) {
  std::vector<Rigid3d> poses;
  const Eigen::Vector3d target(0, 0, scene.table_height);
  for (int k = 0; k < count; ++k) {
    const double angle = 2 * M_PI * k / count;
    const Eigen::Vector3d eye(radius * std::cos(angle), radius * std::sin(angle), scene.table_height + height);
    poses.push_back(LookAt(eye, target, Eigen::Vector3d::UnitZ()));
  }
  return poses;
}

}  // namespace mvf
