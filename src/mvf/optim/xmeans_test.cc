#include "mvf/optim/xmeans.h"

#include <gtest/gtest.h>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

std::vector<Eigen::Vector3d> Blobs(const std::vector<Eigen::Vector3d>& centres, int per_blob, double sigma, Rng& rng) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& c : centres) {
    for (int i = 0; i < per_blob; ++i) points.push_back(c + rng.NormalVector3(sigma));
  }
  return points;
}

TEST(XMeans, FindsThreeSeparatedBlobs) {
  Rng rng(testing::TestSeed());
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {1, 0, 0}, {0, 1, 1}};
  const std::vector<Eigen::Vector3d> points = Blobs(centres, 30, 0.05, rng);
  const XMeansResult result = XMeans(points, {});
  ASSERT_EQ(result.centres.size(), 3u);
  for (int b = 0; b < 3; ++b) {
    // Every point of a blob has its blob's label, and that centre is within 3 sigma/sqrt(n).
    const int label = result.labels[b * 30];
    for (int i = 0; i < 30; ++i) EXPECT_EQ(result.labels[b * 30 + i], label);
    EXPECT_LT((result.centres[label] - centres[b]).norm(), 0.03);
  }
}

TEST(XMeans, KeepsOneGaussianWhole) {
  Rng rng(testing::TestSeed());
  const XMeansResult result = XMeans(Blobs({{0.2, 0.1, 0}}, 60, 0.05, rng), {});
  EXPECT_EQ(result.centres.size(), 1u);
}

TEST(XMeans, IdenticalPointsAreOneCluster) {
  const XMeansResult result = XMeans(std::vector<Eigen::Vector3d>(10, Eigen::Vector3d(1, 2, 3)), {});
  ASSERT_EQ(result.centres.size(), 1u);
  EXPECT_THAT(result.centres[0], testing::MatrixNear(Eigen::Vector3d(1, 2, 3), 1e-12));
}

}  // namespace
}  // namespace mvf
