#include "mvf/objects/shape_detector.h"

#include <numbers>

#include <gtest/gtest.h>

#include "mvf/eval/pose_metrics.h"
#include "mvf/render/renderer.h"
#include "mvf/synth/known_objects.h"
#include "mvf/synth/texture.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

// A wooden table (top at z = 0) with a plain red can standing, a printed grocery box lying on
// its side and an unknown blue cylinder wider than the can, seen by 12 cameras on a ring 40 cm
// above it. The known models are the can, the box and the same box 15% larger. The cloud is
// what the cameras see of the true surfaces (3 mm samples, 1 mm noise); the depth maps and
// images are rendered.
class ShapeDetectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Rng rng(testing::TestSeed());
    TriangleMesh can_mesh = MakeCylinderMesh(0.033, 0.12, 48);
    can_mesh.materials = {Material{"red", Eigen::Vector3f(0.8f, 0.1f, 0.1f), {}}};
    const KnownModel box = MakeGroceryBox("box", rng);
    TriangleMesh large = box.mesh;
    large.Scale(1.15);
    models_ = {MakeObjectModel("can", can_mesh, Symmetry::kCylindrical), MakeObjectModel("box", box.mesh, Symmetry::kNone),
               MakeObjectModel("box_large", large, Symmetry::kNone)};
    // The box lies on its largest face (its smallest extent up, whichever axis that is), turned.
    const Eigen::Vector3d box_size = models_[1].cuboid.sizes();
    int up = 0;
    box_size.minCoeff(&up);
    const Eigen::Quaterniond lay = up == 2   ? Eigen::Quaterniond::Identity()
                                   : up == 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()))
                                             : Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
    truth_ = {{"can", Rigid3d(Eigen::Quaterniond::Identity(), {-0.09, 0.05, 0.06})},
              {"box", Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())) * lay,
                              {0.08, -0.02, 0.5 * box_size[up]})}};
    TriangleMesh unknown = MakeCylinderMesh(0.045, 0.09, 48);
    unknown.materials = {Material{"blue", Eigen::Vector3f(0.1f, 0.2f, 0.8f), {}}};
    unknown.Transform(Rigid3d(Eigen::Quaterniond::Identity(), {0.0, 0.16, 0.045}));

    TriangleMesh table = MakeBoxMesh({1.0, 1.0, 0.02});
    table.Transform(Rigid3d(Eigen::Quaterniond::Identity(), {0, 0, -0.01}));
    table.materials = {Material{"wood", Eigen::Vector3f::Constant(0.6f), MakeWoodTexture(512, rng)}};
    std::vector<TriangleMesh> world_meshes = {table, unknown};
    for (const auto& [name, pose] : truth_) {
      TriangleMesh mesh = FindObjectModel(models_, name)->mesh;
      mesh.Transform(pose);
      world_meshes.push_back(mesh);
    }
    RenderScene scene;
    for (const TriangleMesh& mesh : world_meshes) scene.AddMesh(mesh, {1, 1, true});
    scene.Commit();
    const Camera camera = Camera::Pinhole(320, 240, 300);
    for (int v = 0; v < 12; ++v) {
      const double angle = 2 * std::numbers::pi * v / 12;
      const Rigid3d world_from_camera = LookAt({0.35 * std::cos(angle), 0.35 * std::sin(angle), 0.4}, {0, 0, 0.03}, {0, 0, 1});
      const RenderedView view = RenderView(scene, camera, world_from_camera, {});
      cv::Mat image;
      view.color.convertTo(image, CV_8UC3, 255);
      evidence_.views.push_back({camera, world_from_camera, {v, view.depth}, image});
    }
    // The cloud: surface samples some camera sees, jittered by 1 mm; the table's only near the objects.
    for (const TriangleMesh& mesh : world_meshes) {
      const SurfaceSamples samples = SampleSurface(mesh, 0.003, rng);
      for (std::size_t i = 0; i < samples.points.size(); ++i) {
        const Eigen::Vector3d p = samples.points[i].cast<double>();
        if (p.head<2>().norm() > 0.3) continue;
        const bool seen = std::any_of(evidence_.views.begin(), evidence_.views.end(), [&](const DepthView& view) {
          const Eigen::Vector3d q = view.world_from_camera.Inverse() * p;
          if (q.z() <= 0) return false;
          const Eigen::Vector2d pixel = view.camera.Project(q);
          if (!view.camera.InImage(pixel)) return false;
          const float depth = view.map.depth.at<float>(static_cast<int>(std::lround(pixel.y())), static_cast<int>(std::lround(pixel.x())));
          return std::abs(depth - q.z()) < 0.003;
        });
        if (!seen) continue;
            cloud_.points.push_back((p + rng.NormalVector3(0.001)).cast<float>());
        cloud_.normals.push_back(samples.normals[i]);
        cloud_.colors.push_back(samples.colors[i]);
      }
    }
    evidence_.cloud = &cloud_;
    evidence_.table_plane = Eigen::Vector4d(0, 0, 1, 0);
    Rng sample_rng(1);
    eval_models_ = MakePoseEvalModels(models_, 0.005, sample_rng);
  }

  // ADD (ADD-S when `symmetric` or for the can) of `pose` against the true object `name`, metres.
  double Error(const std::string& name, const Rigid3d& pose, bool symmetric = false) const {
    for (std::size_t m = 0; m < models_.size(); ++m) {
      if (models_[m].name != name) continue;
      for (const auto& [true_name, truth] : truth_) {
        if (true_name == name) return AddError(eval_models_[m].points, truth, pose, symmetric || eval_models_[m].symmetric);
      }
    }
    return std::numeric_limits<double>::infinity();
  }

  std::vector<ObjectModel> models_;
  std::vector<std::pair<std::string, Rigid3d>> truth_;
  PointCloud cloud_;
  ShapeEvidence evidence_;
  std::vector<PoseEvalModel> eval_models_;
};

// Both known objects within 4 mm, the box of the right size and the right way round (its print
// tells the faces apart), nothing on the unknown cylinder.
TEST_F(ShapeDetectorTest, FindsThePlainCanAndTheBoxOfTheRightSizeAndNothingOnTheUnknownCylinder) {
  const ShapeDetectionResult result = DetectObjectsByShape(evidence_, models_, {});
  ASSERT_EQ(result.objects.size(), 2u) << result.BriefReport();
  for (const FusedObject& object : result.objects) {
    SCOPED_TRACE(object.name);
    EXPECT_EQ(object.source, "shape");
    EXPECT_LT(Error(object.name, object.world_from_object), 0.004);
    EXPECT_GE(object.views, 6);
    EXPECT_GT(object.score, 0.5);
  }
}

// An object another detector found is not searched again: with the box given, only the can.
TEST_F(ShapeDetectorTest, SearchesOnlyWhatTheKnownObjectsLeave) {
  FusedObject box;
  box.name = "box";
  box.world_from_object = truth_[1].second;
  const ShapeDetectionResult result = DetectObjectsByShape(evidence_, models_, {}, {box});
  ASSERT_EQ(result.objects.size(), 1u) << result.BriefReport();
  EXPECT_EQ(result.objects[0].name, "can");
  EXPECT_LT(Error(result.objects[0].name, result.objects[0].world_from_object), 0.004);
  ASSERT_EQ(result.confirmed_known.size(), 1u);
}

// A known object another detector put where the depth maps see through it (10 cm above the
// box, in free space) is not confirmed, and the true box is then found by shape.
TEST_F(ShapeDetectorTest, DropsKnownObjectsTheDepthMapsSeeThrough) {
  FusedObject ghost;
  ghost.name = "box";
  ghost.world_from_object = truth_[1].second;
  ghost.world_from_object.translation += Eigen::Vector3d(0.0, 0.0, 0.1);
  const ShapeDetectionResult result = DetectObjectsByShape(evidence_, models_, {}, {ghost});
  EXPECT_TRUE(result.confirmed_known.empty());
  ASSERT_EQ(result.objects.size(), 2u) << result.BriefReport();
}

// Without a table or without normals there is nothing to search; bad options are an error.
TEST_F(ShapeDetectorTest, NeedsATableAndNormalsAndValidOptions) {
  ShapeEvidence no_table = evidence_;
  no_table.table_plane.setZero();
  EXPECT_TRUE(DetectObjectsByShape(no_table, models_, {}).objects.empty());
  PointCloud bare = cloud_;
  bare.normals.clear();
  ShapeEvidence no_normals = evidence_;
  no_normals.cloud = &bare;
  EXPECT_TRUE(DetectObjectsByShape(no_normals, models_, {}).objects.empty());
  ShapeDetectorOptions bad;
  bad.min_coverage = 0;
  EXPECT_THROW(DetectObjectsByShape(evidence_, models_, bad), std::invalid_argument);
}

// Point pairs alone: the can's and the box's best pose clusters hold their true poses (up to the
// box's shape symmetries, which the verification's colours resolve).
TEST_F(ShapeDetectorTest, PointPairsPutTheTruePoseAmongTheBestClusters) {
  for (const auto& [name, pose] : truth_) {
    SCOPED_TRACE(name);
    const ObjectModel& model = *FindObjectModel(models_, name);
    const PointPairModel pairs(model, {});
    std::vector<Eigen::Vector3f> points, normals, sparse, sparse_normals;
    for (std::size_t i = 0; i < cloud_.size(); ++i) {
      if ((cloud_.points[i].cast<double>() - pose.translation).norm() < 0.6 * pairs.Diameter() && cloud_.points[i].z() > 0.005) {
        points.push_back(cloud_.points[i]);
        normals.push_back(cloud_.normals[i]);
      }
    }
    VoxelDownsample(points, normals, pairs.Spacing(), &sparse, &sparse_normals);
    const std::vector<PosePeak> peaks = pairs.Match(sparse, sparse_normals, 5);
    ASSERT_FALSE(peaks.empty());
    double best = std::numeric_limits<double>::infinity();
    // The symmetric distance: a box's half turns are shape symmetries.
    for (const PosePeak& peak : peaks) best = std::min(best, Error(name, peak.scene_from_model, /*symmetric=*/true));
    EXPECT_LT(best, 0.015);
  }
}

}  // namespace
}  // namespace mvf
