#include "mvf/render/renderer.h"

#include <algorithm>
#include <cmath>

#include <tbb/parallel_for.h>

#include "mvf/util/check.h"
#include "mvf/util/options.h"

namespace mvf {

namespace {

constexpr float kNear = 1e-4f;
constexpr float kFar = 1e4f;

Eigen::Vector3f ShadingNormal(const TriangleMesh& mesh, const RenderScene::Hit& hit) {
  if (mesh.vertex_normals.size() == mesh.vertices.size()) {
    const Eigen::Vector3i& t = mesh.triangles[hit.triangle];
    const Eigen::Vector3f n = (1 - hit.u - hit.v) * mesh.vertex_normals[t[0]] +
                              hit.u * mesh.vertex_normals[t[1]] + hit.v * mesh.vertex_normals[t[2]];
    if (n.squaredNorm() > 1e-12f) return n.normalized();
  }
  return hit.geometric_normal.normalized();
}

}  // namespace

bool RenderOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpen("direction_to_light.norm()", direction_to_light.norm(), 0.5, 1.5)
      .InRange("light_intensity", light_intensity, 0.0, 2.0)
      .InRange("ambient", ambient, 0.0, 1.0)
      .InRange("supersampling", supersampling, 1, 4);
}

RenderedView RenderView(const RenderScene& scene, const Camera& camera,
                        const Rigid3d& world_from_camera, const RenderOptions& options) {
  THROW_CHECK_OPTIONS(options);
  RenderedView view;
  view.color.create(camera.height, camera.width, CV_32FC3);
  view.depth.create(camera.height, camera.width, CV_32F);
  view.instance.create(camera.height, camera.width, CV_16U);
  view.class_id.create(camera.height, camera.width, CV_8U);
  const Eigen::Matrix3f rotation = world_from_camera.RotationMatrix().cast<float>();
  const Eigen::Vector3f origin = world_from_camera.translation.cast<float>();
  const Eigen::Vector3f to_light = options.direction_to_light.normalized().cast<float>();
  const int n = options.supersampling;

  // Shading of one ray with direction (x, y, 1) in the camera frame; returns the hit for the
  // caller's depth and masks.
  auto shade = [&](const Eigen::Vector2d& pixel, Eigen::Vector3f* color) {
    const Eigen::Vector3f direction = rotation * camera.PixelToRay(pixel).cast<float>();
    const std::optional<RenderScene::Hit> hit = scene.Intersect(origin, direction, kNear, kFar);
    if (!hit) {
      *color = Eigen::Vector3f::Zero();
      return hit;
    }
    const TriangleMesh& mesh = scene.mesh(hit->mesh);
    Eigen::Vector3f normal = ShadingNormal(mesh, *hit);
    if (normal.dot(direction) > 0) normal = -normal;  // two-sided
    float diffuse = std::max(0.0f, normal.dot(to_light));
    if (diffuse > 0 && options.shadows) {
      const Eigen::Vector3f point = origin + hit->distance * direction;
      // Offset along the geometric normal (towards the viewer) to avoid self-shadowing acne.
      Eigen::Vector3f offset_normal = hit->geometric_normal.normalized();
      if (offset_normal.dot(direction) > 0) offset_normal = -offset_normal;
      if (scene.Occluded(point + 1e-4f * offset_normal, to_light, 0.0f, kFar)) diffuse = 0;
    }
    const float light = static_cast<float>(options.ambient) +
                        static_cast<float>(options.light_intensity) * diffuse;
    *color = light * mesh.AlbedoAt(hit->triangle, hit->u, hit->v);
    return hit;
  };

  // Pass 1: one ray through each pixel centre gives depth, masks and a first colour.
  cv::Mat mesh_index(camera.height, camera.width, CV_32S);
  tbb::parallel_for(0, camera.height, [&](int row) {
    auto* color_row = view.color.ptr<cv::Vec3f>(row);
    auto* depth_row = view.depth.ptr<float>(row);
    auto* instance_row = view.instance.ptr<std::uint16_t>(row);
    auto* class_row = view.class_id.ptr<std::uint8_t>(row);
    auto* mesh_row = mesh_index.ptr<int>(row);
    for (int col = 0; col < camera.width; ++col) {
      Eigen::Vector3f color;
      const std::optional<RenderScene::Hit> hit = shade(Eigen::Vector2d(col, row), &color);
      color_row[col] = cv::Vec3f(color.x(), color.y(), color.z());
      // The direction's camera z component is 1, so the hit distance is the z-depth.
      depth_row[col] = hit ? hit->distance : 0.0f;
      instance_row[col] = hit ? scene.labels(hit->mesh).instance_id : 0;
      class_row[col] = hit ? scene.labels(hit->mesh).class_id : 0;
      mesh_row[col] = hit ? static_cast<int>(hit->mesh) : -1;
    }
  });
  if (n == 1) return view;

  // Pass 2 (anti-aliasing where it shows): pixels at a silhouette, a depth step or a colour
  // edge get the mean of n x n stratified rays. Flat, smooth regions keep their single ray.
  const cv::Mat first_color = view.color.clone();
  constexpr float kDepthStep = 0.02f;    // relative
  constexpr float kColorStep = 0.06f;    // per channel, on [0, 1]
  tbb::parallel_for(0, camera.height, [&](int row) {
    for (int col = 0; col < camera.width; ++col) {
      const int mesh = mesh_index.at<int>(row, col);
      const float depth = view.depth.at<float>(row, col);
      const cv::Vec3f color = first_color.at<cv::Vec3f>(row, col);
      bool edge = false;
      for (const auto& [dr, dc] : {std::pair{0, 1}, {1, 0}, {0, -1}, {-1, 0}}) {
        const int r = row + dr, c = col + dc;
        if (r < 0 || c < 0 || r >= camera.height || c >= camera.width) continue;
        const cv::Vec3f other = first_color.at<cv::Vec3f>(r, c);
        edge |= mesh_index.at<int>(r, c) != mesh ||
                std::abs(view.depth.at<float>(r, c) - depth) > kDepthStep * depth ||
                std::abs(other[0] - color[0]) + std::abs(other[1] - color[1]) + std::abs(other[2] - color[2]) >
                    3 * kColorStep;
        if (edge) break;
      }
      if (!edge) continue;
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          Eigen::Vector3f sample;
          shade(Eigen::Vector2d(col - 0.5 + (sx + 0.5) / n, row - 0.5 + (sy + 0.5) / n), &sample);
          sum += sample;
        }
      }
      sum /= static_cast<float>(n * n);
      view.color.at<cv::Vec3f>(row, col) = cv::Vec3f(sum.x(), sum.y(), sum.z());
    }
  });
  return view;
}

}  // namespace mvf
