// A coloured surface mesh of the scene by TSDF fusion of the fused depth maps (Open3D's
// ScalableTSDFVolume: truncated signed distances averaged over the views in a sparse voxel hash,
// then marching cubes), as KinectFusion does with a depth camera. The depth maps it integrates
// are the consistency-checked ones (depth_fusion.h), so the mesh covers what the cloud covers,
// with the views' depths averaged along each surface instead of point by point. The volume only
// holds voxels near some view's surface, so it does not carve away an outlier far from every
// other surface: the fusion's consistency and free-space tests do that before.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/recon/depth_fusion.h"
#include "mvf/util/options.h"

namespace mvf {

struct SurfaceMeshOptions {
  // Made only on request (run --mesh): it is for viewing and export (OUT/mesh.ply, the viewer's
  // surface layer), nothing downstream reads it, and it was 1.2 s of the 60-frame e2e run's 18.1.
  bool enabled = false;
  // TSDF voxel edge, > 0; at least the views' median pixel footprint (depth / focal length), and
  // coarser where the surface seen would give more than max_triangles; the truncation grows with it.
  double voxel_size_m = 0.002;
  // The mesh's size, and with it the volume's memory and time, is bounded: the voxel grows until
  // the surface the views cross is expected to give at most this many triangles, >= 1000.
  int max_triangles = 500000;
  double truncation_m = 0.008;    // signed distances are truncated at this, > voxel_size_m
  double max_depth_m = 3.0;       // depths beyond this are not integrated, > 0
  int max_views = 0;              // integrate at most this many views, evenly spaced; 0 = all, >= 0
  // Voxels per edge of the volume's allocation unit: a view updates every voxel of each unit its
  // surface's truncation band touches, so smaller units waste fewer, [4, 64].
  int unit_resolution = 8;
  // Connected pieces of fewer triangles are dropped (specks of one stray depth), >= 0.
  int min_component_triangles = 500;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(SurfaceMeshOptions);

struct SurfaceMesh {
  TriangleMesh mesh;                        // world frame, with vertex normals
  std::vector<Eigen::Vector3f> colors;      // per vertex, RGB in [0, 1]
  double voxel_size_m = 0;                  // the TSDF voxel it was extracted at
};

// Integrates `views` (depth in metres, 0 = none; pinhole cameras) into one TSDF and extracts its
// zero crossing, at most options.max_triangles triangles. Views with no depth are skipped; an
// empty mesh when none has any.
SurfaceMesh MeshFromDepthMaps(const std::vector<FusionView>& views, const SurfaceMeshOptions& options);

}  // namespace mvf
