#include "mvf/recon/surface_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <opencv2/imgproc.hpp>

#include "mvf/geometry/cell_key.h"
#include "mvf/util/check.h"
#include "mvf/util/disjoint_sets.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

// Per triangle, the index (< number of triangles) of its connected piece: triangles sharing a
// vertex are connected (marching cubes shares the vertices of neighbouring cells). Union-find
// over the vertices; Open3D's ClusterConnectedTriangles builds an edge hash map instead, which
// cost more than the integration here.
std::vector<int> TriangleComponents(const open3d::geometry::TriangleMesh& mesh) {
  DisjointSets sets(static_cast<int>(mesh.vertices_.size()));
  for (const Eigen::Vector3i& t : mesh.triangles_) {
    sets.Union(t[0], t[1]);
    sets.Union(t[0], t[2]);
  }
  std::vector<int> label(mesh.vertices_.size(), -1), component(mesh.triangles_.size());
  int next = 0;
  for (std::size_t t = 0; t < mesh.triangles_.size(); ++t) {
    int& l = label[sets.Find(mesh.triangles_[t][0])];
    if (l < 0) l = next++;
    component[t] = l;
  }
  return component;
}

// The number of cells of edge `cell` that the views' surfaces cross, from the back-projections of
// every `stride`-th pixel (within `max_depth`).
std::size_t SurfaceCells(const std::vector<FusionView>& views, double cell, int stride, double max_depth) {
  std::unordered_set<std::int64_t> cells;
  for (const FusionView& view : views) {
    for (int y = 0; y < view.depth.rows; y += stride) {
      for (int x = 0; x < view.depth.cols; x += stride) {
        const float d = view.depth.at<float>(y, x);
        if (d <= 0 || d > max_depth) continue;
        const Eigen::Vector3d p = view.world_from_camera * (d * view.camera.PixelToRay(Eigen::Vector2d(x, y)));
        // Cells centred on the origin, so that a plane through it (a table at z = 0, as the world
        // frames of generated captures put it) is not split between two layers by its noise.
        cells.insert(CellKey((p / cell).array().round().cast<int>()));
      }
    }
  }
  return cells.size();
}

// The zero crossing of the views' truncated signed distances at `voxel`, without the pieces of
// fewer than options.min_component_triangles triangles.
std::shared_ptr<open3d::geometry::TriangleMesh> TsdfSurface(const std::vector<FusionView>& views, double voxel,
                                                            const SurfaceMeshOptions& options) {
  const double truncation = options.truncation_m * voxel / options.voxel_size_m;
  open3d::pipelines::integration::ScalableTSDFVolume volume(
      voxel, truncation, open3d::pipelines::integration::TSDFVolumeColorType::RGB8,
      options.unit_resolution);
  // Every `stride`-th view: neighbouring reference views see nearly the same surface, and the
  // volume's time grows with the views.
  const std::size_t stride =
      options.max_views > 0 ? std::max<std::size_t>(1, (views.size() + options.max_views - 1) / options.max_views) : 1;
  for (std::size_t v = 0; v < views.size(); v += stride) {
    const FusionView& view = views[v];
    THROW_CHECK(!view.camera.HasDistortion() && view.depth.type() == CV_32F && view.color.type() == CV_8UC3 &&
                view.depth.size() == view.color.size() && view.depth.cols == view.camera.width &&
                view.depth.rows == view.camera.height);
    if (cv::countNonZero(view.depth) == 0) continue;
    open3d::geometry::RGBDImage rgbd;
    rgbd.depth_.Prepare(view.depth.cols, view.depth.rows, 1, 4);
    rgbd.color_.Prepare(view.color.cols, view.color.rows, 3, 1);
    cv::Mat depth(view.depth.rows, view.depth.cols, CV_32F, rgbd.depth_.data_.data());
    cv::Mat rgb(view.color.rows, view.color.cols, CV_8UC3, rgbd.color_.data_.data());
    // Depths beyond the limit are left out, as Open3D's own depth conversion does.
    cv::threshold(view.depth, depth, options.max_depth_m, 0, cv::THRESH_TOZERO_INV);
    cv::cvtColor(view.color, rgb, cv::COLOR_BGR2RGB);
    const open3d::camera::PinholeCameraIntrinsic intrinsic(view.camera.width, view.camera.height, view.camera.fx,
                                                           view.camera.fy, view.camera.cx, view.camera.cy);
    volume.Integrate(rgbd, intrinsic, view.world_from_camera.Inverse().ToMatrix());
  }
  std::shared_ptr<open3d::geometry::TriangleMesh> extracted = volume.ExtractTriangleMesh();
  if (options.min_component_triangles > 0 && !extracted->triangles_.empty()) {
    const std::vector<int> component = TriangleComponents(*extracted);
    std::vector<int> size(extracted->triangles_.size(), 0);
    for (int c : component) ++size[c];
    std::vector<bool> remove(extracted->triangles_.size());
    for (std::size_t t = 0; t < remove.size(); ++t) remove[t] = size[component[t]] < options.min_component_triangles;
    extracted->RemoveTrianglesByMask(remove);
    extracted->RemoveUnreferencedVertices();
  }
  return extracted;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(SurfaceMeshOptions, enabled, voxel_size_m, max_triangles, truncation_m, max_depth_m, max_views, unit_resolution, min_component_triangles)

bool SurfaceMeshOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("voxel_size_m", voxel_size_m, 0)
      .AtLeast("max_triangles", max_triangles, 1000)
      .Greater("truncation_m", truncation_m, voxel_size_m)
      .Greater("max_depth_m", max_depth_m, 0)
      .AtLeast("max_views", max_views, 0)
      .InRange("unit_resolution", unit_resolution, 4, 64)
      .AtLeast("min_component_triangles", min_component_triangles, 0);
}

SurfaceMesh MeshFromDepthMaps(const std::vector<FusionView>& views, const SurfaceMeshOptions& options) {
  THROW_CHECK_OPTIONS(options);
  // Voxels finer than the pixels' footprint on the surface add nothing but time: the voxel is at
  // least the median depth over the focal length, the truncation as many voxels as asked.
  std::vector<float> depths;
  for (const FusionView& view : views) {
    for (int y = 0; y < view.depth.rows; y += 8) {
      for (int x = 0; x < view.depth.cols; x += 8) {
        if (const float d = view.depth.at<float>(y, x); d > 0) depths.push_back(d / static_cast<float>(view.camera.fx));
      }
    }
  }
  double voxel = options.voxel_size_m;
  if (!depths.empty()) {
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const double footprint = depths[depths.size() / 2];
    voxel = std::max(voxel, footprint);
    // The surface is counted in cells four voxels wide, from pixels at most half a cell apart; a
    // smooth surface crosses 16 times as many voxels, and marching cubes gives 1.5 to 3.5
    // triangles per voxel crossed (more where the views' depths disagree a little: measured on
    // generated and real captures), so the upper end keeps the first try within the budget.
    constexpr double kTrianglesPerVoxel = 3.5;
    const double cell = 4 * voxel;
    const int stride = std::max(1, static_cast<int>(cell / (2 * footprint)));
    const double expected =
        kTrianglesPerVoxel * 16 * static_cast<double>(SurfaceCells(views, cell, stride, options.max_depth_m));
    if (expected > options.max_triangles) voxel *= std::sqrt(expected / options.max_triangles);
  }
  std::shared_ptr<open3d::geometry::TriangleMesh> extracted = TsdfSurface(views, voxel, options);
  // Where the surface is rougher than the estimate allows, once more with a voxel coarser by the
  // excess: the triangles fall as about 1 / voxel^2.
  while (extracted->triangles_.size() > static_cast<std::size_t>(options.max_triangles)) {
    voxel *= 1.05 * std::sqrt(static_cast<double>(extracted->triangles_.size()) / options.max_triangles);
    extracted = TsdfSurface(views, voxel, options);
  }
  extracted->ComputeVertexNormals();
  SurfaceMesh result;
  result.voxel_size_m = voxel;
  const std::size_t n = extracted->vertices_.size();
  result.mesh.vertices.reserve(n);
  result.mesh.vertex_normals.reserve(n);
  result.colors.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    result.mesh.vertices.push_back(extracted->vertices_[i].cast<float>());
    result.mesh.vertex_normals.push_back(extracted->vertex_normals_[i].cast<float>());
    result.colors.push_back(extracted->vertex_colors_[i].cast<float>());
  }
  result.mesh.triangles = extracted->triangles_;
  return result;
}

}  // namespace mvf
