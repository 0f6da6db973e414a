#include "mvf/shapes/multiview_voting.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// Noisy surface points of a solid (without its face on z = 0).
InstancePoints Instance(int view, const Primitive& shape, PrimitiveClass label, Rng& rng) {
  InstancePoints instance{view, label, 0.9, {}, {}};
  const SurfaceSamples samples = SampleSurface(shape.ToMesh(), 0.004, rng);
  for (std::size_t k = 0; k < samples.points.size(); ++k) {
    if (samples.points[k].z() < 1e-4 || rng.Bernoulli(0.3)) continue;  // each view sees most of it
    instance.points.push_back(samples.points[k] + rng.NormalVector3(0.001).cast<float>());
    instance.normals.push_back(samples.normals[k]);
  }
  return instance;
}

InstancePoints Merge(InstancePoints a, const InstancePoints& b) {
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  return a;
}

class MultiViewVotingTest : public ::testing::Test {
 protected:
  // Two boxes touching at x = 0, 8 views; view 4 merges them into one instance and view 5 sees a
  // noise blob.
  void SetUp() override {
    Rng rng(testing::TestSeed());
    for (int view = 0; view < 8; ++view) {
      InstancePoints a = Instance(view, left_, PrimitiveClass::kCuboid, rng);
      InstancePoints b = Instance(view, right_, view == 2 ? PrimitiveClass::kCylinder : PrimitiveClass::kCuboid, rng);
      if (view == 4) {
        instances_.push_back(Merge(a, b));
      } else {
        instances_.push_back(a);
        instances_.push_back(b);
      }
      if (view == 5) {
        InstancePoints blob{view, PrimitiveClass::kCylinder, 0.5, {}, {}};
        for (int i = 0; i < 300; ++i) {
          blob.points.push_back(Eigen::Vector3f(0.3f, 0.3f, 0.05f) + rng.NormalVector3(0.01).cast<float>());
          blob.normals.push_back(Eigen::Vector3f::UnitZ());
        }
        instances_.push_back(blob);
      }
    }
  }
  const Primitive left_ = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.0405, 0, 0.04}), {0.08, 0.1, 0.08});
  const Primitive right_ = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.0305, 0, 0.04}), {0.06, 0.1, 0.08});
  std::vector<InstancePoints> instances_;
};

TEST_F(MultiViewVotingTest, SequentialKeepsTouchingBoxesApartAndDropsTheBlob) {
  const MultiViewVotingResult result = VoteMultiView(instances_, {});
  ASSERT_EQ(result.objects.size(), 2u);
  for (const MergedObject& object : result.objects) {
    EXPECT_EQ(object.label, PrimitiveClass::kCuboid);
    int in_left = 0, in_right = 0;
    for (const Eigen::Vector3d& p : object.points) {
      in_left += left_.SignedDistance(p) < 0.004;
      in_right += right_.SignedDistance(p) < 0.004;
    }
    const double purity = static_cast<double>(std::max(in_left, in_right)) / object.points.size();
    EXPECT_GT(purity, 0.95);
    EXPECT_GE(object.views, 7);
  }
}

TEST_F(MultiViewVotingTest, MajorityVotingMergesTouchingBoxesOfOneClass) {
  MultiViewVotingOptions options;
  options.method = VotingMethod::kMajority;
  const MultiViewVotingResult result = VoteMultiView(instances_, options);
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_EQ(result.objects[0].label, PrimitiveClass::kCuboid);
}

}  // namespace
}  // namespace mvf
