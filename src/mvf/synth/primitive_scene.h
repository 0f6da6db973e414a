// Analytic tabletop scenes of primitives for the tests of Level 2: a horizontal table top
// (world z up) with solids resting on it, as a sampled cloud or as exact depth maps.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/optim/table_plane.h"
#include "mvf/util/random.h"

namespace mvf {

struct PrimitiveScene {
  double table_height = 0.75;      // z of the table top
  double table_half_size = 0.4;    // the top spans [-h, h]^2 in x and y
  std::vector<Primitive> objects;  // resting on the top
};

// The scene's table top as a TablePlane: the plane z = table_height, its frame the world's axes
// at the origin's foot, its hull the top's square.
TablePlane SceneTable(const PrimitiveScene& scene);

// Points about `spacing` apart on every surface a camera above could see (the top outside the
// objects, the objects without their resting faces), with Gaussian noise `noise_sigma` per axis
// and unit normals.
PointCloud SampleScene(const PrimitiveScene& scene, double spacing, double noise_sigma, Rng& rng);

// Exact z-depth (CV_32F metres, 0 = nothing) of the scene seen by a pinhole camera.
cv::Mat RenderSceneDepth(const PrimitiveScene& scene, const Camera& camera, const Rigid3d& world_from_camera);

// Cameras on a circle of `radius` at `height` above the table, looking at its centre.
std::vector<Rigid3d> CirclePoses(const PrimitiveScene& scene, int count, double radius, double height);

}  // namespace mvf
