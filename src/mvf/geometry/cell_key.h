// One 64-bit key per cell of a 3D grid, for hashing or sorting points by voxel: 21 bits per axis,
// so cells are told apart within 2^21 of each other on every axis (+-10 km at 1 cm; indices wrap
// beyond).
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace mvf {

inline std::int64_t CellKey(const Eigen::Vector3i& cell) {
  constexpr std::int64_t kMask = 0x1FFFFF;
  return ((cell.x() & kMask) << 42) | ((cell.y() & kMask) << 21) | (cell.z() & kMask);
}

// The cell of `point` on the grid of `size` whose corner is the origin.
inline Eigen::Vector3i GridCell(const Eigen::Vector3f& point, double size) {
  return (point.cast<double>() / size).array().floor().cast<int>();
}

}  // namespace mvf
