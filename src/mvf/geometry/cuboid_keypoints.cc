#include "mvf/geometry/cuboid_keypoints.h"

namespace mvf {

std::array<Eigen::Vector3d, kNumCuboidKeypoints> CuboidKeypoints(const Eigen::AlignedBox3d& cuboid) {
  // Signs of (x, y, z) per corner, DOPE order.
  static constexpr int kSigns[8][3] = {{1, -1, 1},  {-1, -1, 1},  {-1, 1, 1},  {1, 1, 1},
                                       {1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}};
  const Eigen::Vector3d centre = cuboid.center();
  const Eigen::Vector3d half = 0.5 * cuboid.sizes();
  std::array<Eigen::Vector3d, kNumCuboidKeypoints> keypoints;
  for (int i = 0; i < 8; ++i) {
    keypoints[i] = centre + Eigen::Vector3d(kSigns[i][0], kSigns[i][1], kSigns[i][2]).cwiseProduct(half);
  }
  keypoints[8] = centre;
  return keypoints;
}

int CuboidDetection::NumPresent() const {
  int count = 0;
  for (int k = 0; k < kNumCuboidKeypoints; ++k) count += Has(k) ? 1 : 0;
  return count;
}

double CuboidDetection::AverageConfidence() const {
  double sum = 0;
  for (double c : confidence) sum += c;
  return sum / kNumCuboidKeypoints;
}

}  // namespace mvf
