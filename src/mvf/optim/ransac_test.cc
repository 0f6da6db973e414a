#include "mvf/optim/ransac.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A 2D line a x + b y + c = 0 through two points.
class LineEstimator {
 public:
  using Model = Eigen::Vector3d;
  static constexpr int kSampleSize = 2;
  explicit LineEstimator(const std::vector<Eigen::Vector2d>& points) : points_(points) {}
  std::size_t NumData() const { return points_.size(); }
  bool Estimate(const std::size_t* sample, Model* model) const {
    const Eigen::Vector2d d = points_[sample[1]] - points_[sample[0]];
    if (d.norm() < 1e-12) return false;
    const Eigen::Vector2d n(-d.y() / d.norm(), d.x() / d.norm());
    *model = Eigen::Vector3d(n.x(), n.y(), -n.dot(points_[sample[0]]));
    return true;
  }
  double Residual(const Model& m, std::size_t i) const { return std::abs(m.head<2>().dot(points_[i]) + m.z()); }

 private:
  const std::vector<Eigen::Vector2d>& points_;
};

TEST(Ransac, FindsLineAmongSixtyPercentOutliersAndIsDeterministic) {
  Rng rng(testing::TestSeed());
  std::vector<Eigen::Vector2d> points;
  std::vector<char> truth;
  for (int i = 0; i < 400; ++i) {
    const bool inlier = i % 5 < 2;
    const double x = rng.Uniform(-1, 1);
    points.emplace_back(x, inlier ? 0.5 * x + 0.2 + rng.Normal(0, 0.002) : rng.Uniform(-1, 1));
    truth.push_back(inlier);
  }
  const RansacOptions options{.inlier_threshold = 0.01, .seed = 7};
  const RansacResult<Eigen::Vector3d> a = Ransac(LineEstimator(points), options);
  ASSERT_TRUE(a.model);
  const Eigen::Vector3d line = *a.model / -a.model->y();  // y = 0.5 x + 0.2  ->  (0.5, -1, 0.2)
  EXPECT_NEAR(line.x(), 0.5, 0.02);
  EXPECT_NEAR(line.z(), 0.2, 0.01);
  int recovered = 0;
  for (std::size_t i = 0; i < points.size(); ++i) recovered += truth[i] && a.inliers[i];
  EXPECT_GE(recovered, 155);  // of 160
  EXPECT_LT(a.iterations, 200);  // adaptive stopping
  const RansacResult<Eigen::Vector3d> b = Ransac(LineEstimator(points), options);
  EXPECT_EQ(*a.model, *b.model);
}

TEST(Ransac, TooFewDataGiveNoModel) {
  const std::vector<Eigen::Vector2d> points = {{0, 0}};
  EXPECT_FALSE(Ransac(LineEstimator(points), RansacOptions{}).model);
}

}  // namespace
}  // namespace mvf
