// The 9 cuboid keypoints of DOPE: 8 corners and the centre of an object's cuboid, in DOPE's order
// (REFERENCE.md). With object axes x right, y down, z front and size (w, h, d):
//   0 (+w,-h,+d)/2  1 (-w,-h,+d)/2  2 (-w,+h,+d)/2  3 (+w,+h,+d)/2
//   4 (+w,-h,-d)/2  5 (-w,-h,-d)/2  6 (-w,+h,-d)/2  7 (+w,+h,-d)/2  8 centre
#pragma once

#include <array>

#include <Eigen/Geometry>

namespace mvf {

inline constexpr int kNumCuboidKeypoints = 9;

// Keypoints of `cuboid` (object frame), in DOPE order.
std::array<Eigen::Vector3d, kNumCuboidKeypoints> CuboidKeypoints(const Eigen::AlignedBox3d& cuboid);

}  // namespace mvf
