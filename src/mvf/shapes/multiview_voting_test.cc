#include "mvf/shapes/multiview_voting.h"

#include <gtest/gtest.h>

#include "mvf/geometry/mesh.h"
#include "mvf/synth/primitive_scene.h"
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

TEST(VoteMultiView, ObjectsSeenInPartsJoinTheViewThatSeesThemWhole) {
  // A tall can that the first two views see as four bands (the segmentation cut it), each under
  // min_overlap of what the later six views see whole.
  const Primitive can = Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0, 0, 0.078}), 0.058, 0.156);
  Rng rng(testing::TestSeed());
  std::vector<InstancePoints> instances;
  for (int view = 0; view < 8; ++view) {
    const InstancePoints whole = Instance(view, can, PrimitiveClass::kCylinder, rng);
    if (view >= 2) {
      instances.push_back(whole);
      continue;
    }
    for (int band = 0; band < 4; ++band) {
      InstancePoints part{view, PrimitiveClass::kCylinder, 0.9, {}, {}};
      for (std::size_t k = 0; k < whole.points.size(); ++k) {
        if (static_cast<int>(whole.points[k].z() / 0.039) != band) continue;
        part.points.push_back(whole.points[k]);
        part.normals.push_back(whole.normals[k]);
      }
      instances.push_back(part);
    }
  }
  const MultiViewVotingResult result = VoteMultiView(instances, {});
  ASSERT_EQ(result.objects.size(), 1u);
  EXPECT_EQ(result.objects[0].views, 8);
  double low = 1, high = 0;
  for (const Eigen::Vector3d& p : result.objects[0].points) {
    low = std::min(low, p.z());
    high = std::max(high, p.z());
  }
  EXPECT_GT(high - low, 0.15);
}

TEST(FilterByDetectionShare, DropsAnObjectFewOfTheViewsThatSeeItDetected) {
  PrimitiveScene scene;
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, scene.table_height + 0.05}), {0.1, 0.1, 0.1}));
  const Camera camera = Camera::Pinhole(160, 120, 150);
  std::vector<VirtualView> views;
  for (const Rigid3d& pose : CirclePoses(scene, 10, 0.4, 0.4)) {
    views.push_back({0, camera, pose, {}, RenderSceneDepth(scene, camera, pose)});
  }
  Rng rng(testing::TestSeed());
  const SurfaceSamples samples = SampleSurface(scene.objects[0].ToMesh(), 0.005, rng);
  MergedObject object;
  for (const Eigen::Vector3f& p : samples.points) {
    if (p.z() > scene.table_height + 1e-4) object.points.push_back(p.cast<double>());
  }
  object.normals.assign(object.points.size(), Eigen::Vector3d::Zero());
  object.views = 8;  // seen by all 10 views, detected in 8
  MergedObject fragment = object;
  fragment.views = 2;
  std::vector<MergedObject> objects = {object, fragment};
  EXPECT_EQ(FilterByDetectionShare(views, 0.3, &objects), 1);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].views, 8);
}

}  // namespace
}  // namespace mvf
