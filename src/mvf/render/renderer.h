// Renders a RenderScene through a camera: colour with texture and Lambert shading (optionally
// with cast shadows), z-depth, instance and class masks.
#pragma once

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/render/render_scene.h"

namespace mvf {

struct RenderOptions {
  // Unit vector from the scene towards a directional light, world frame.
  Eigen::Vector3d direction_to_light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  double light_intensity = 0.8;  // diffuse light, [0, 2]
  double ambient = 0.3;          // ambient light, [0, 1]
  bool shadows = true;           // cast shadow rays towards the light
  // Anti-aliasing: pixels at silhouettes, depth steps and colour edges average n x n stratified
  // rays (1 = one ray through each pixel centre). Depth and masks always use the centre ray.
  // Range [1, 4].
  int supersampling = 1;
  bool Check(std::string* why) const;
};

struct RenderedView {
  cv::Mat color;     // CV_32FC3, BGR in [0, 1] (OpenCV channel order)
  cv::Mat depth;     // CV_32F, z-depth in metres along the optical axis; 0 where nothing was hit
  cv::Mat instance;  // CV_16U, RenderLabels::instance_id of the visible mesh
  cv::Mat class_id;  // CV_8U, RenderLabels::class_id of the visible mesh
};

// Renders every pixel (rows in parallel). Pixel centres at integer coordinates (camera.h).
RenderedView RenderView(const RenderScene& scene, const Camera& camera,
                        const Rigid3d& world_from_camera, const RenderOptions& options);

}  // namespace mvf
