// The 9 cuboid keypoints of DOPE: 8 corners and the centre of an object's cuboid, in DOPE's order
// (docs/references.md). With object axes x right, y down, z front and size (w, h, d):
//   0 (+w,-h,+d)/2  1 (-w,-h,+d)/2  2 (-w,+h,+d)/2  3 (+w,+h,+d)/2
//   4 (+w,-h,-d)/2  5 (-w,-h,-d)/2  6 (-w,+h,-d)/2  7 (+w,+h,-d)/2  8 centre
#pragma once

#include <array>
#include <string>

#include <Eigen/Geometry>

namespace mvf {

inline constexpr int kNumCuboidKeypoints = 9;

// Keypoints of `cuboid` (object frame), in DOPE order.
std::array<Eigen::Vector3d, kNumCuboidKeypoints> CuboidKeypoints(const Eigen::AlignedBox3d& cuboid);

// One detection of one known object in one image: its 9 cuboid keypoints in DOPE order, each
// present or missing, with a confidence. The output of every keypoint detector (objects/), of the
// detection simulator (synth/) and of the detection files (io/).
struct CuboidDetection {
  std::string object;  // the known object's name (scene.json)
  // Pixels (pixel-centre convention, geometry/camera.h) of the image as captured (distorted);
  // meaningful only where the keypoint is present.
  std::array<Eigen::Vector2d, kNumCuboidKeypoints> keypoints_px{};
  // Per keypoint in (0, 1]; 0 = missing.
  std::array<double, kNumCuboidKeypoints> confidence{};

  bool Has(int keypoint) const { return confidence[keypoint] > 0; }
  int NumPresent() const;
  // Mean confidence over all 9 keypoints (missing ones count 0): the paper's w_avg.
  double AverageConfidence() const;
};

}  // namespace mvf
