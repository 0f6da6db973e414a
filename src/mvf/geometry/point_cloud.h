#pragma once

#include <vector>

#include <Eigen/Core>

namespace mvf {

// A point cloud; `colors` (RGB in [0, 1]) and `normals` are empty or one per point.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> colors;
  std::vector<Eigen::Vector3f> normals;

  std::size_t size() const { return points.size(); }
  bool HasColors() const { return !points.empty() && colors.size() == points.size(); }
  bool HasNormals() const { return !points.empty() && normals.size() == points.size(); }
};

}  // namespace mvf
