#include "mvf/shapes/primitive_shapes.h"

#include <gtest/gtest.h>

#include "mvf/eval/primitive_metrics.h"
#include "mvf/synth/primitive_scene.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

constexpr double kTableZ = 0.75;

TablePlane Table() {
  PrimitiveScene scene;
  scene.table_height = kTableZ;
  return SceneTable(scene);
}

// The solids' surfaces above the table (3 mm samples, 0.5 mm noise) as one object the views merged.
MergedObject OneMergedObject(const std::vector<Primitive>& solids) {
  Rng rng(testing::TestSeed());
  MergedObject object;
  object.views = 20;
  for (const Primitive& solid : solids) {
    const SurfaceSamples samples = SampleSurface(solid.ToMesh(), 0.003, rng);
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      if (samples.points[i].z() < kTableZ + 1e-4) continue;
      object.points.push_back(samples.points[i].cast<double>() + rng.NormalVector3(0.0005));
      object.normals.push_back(samples.normals[i].cast<double>());
    }
  }
  return object;
}

// Each true solid's nearest fitted solid is of its type and within 4 mm of it.
void ExpectEachSolidFitted(const std::vector<FittedPrimitive>& fitted, const std::vector<Primitive>& truth) {
  for (const Primitive& solid : truth) {
    SCOPED_TRACE(solid.size.transpose());
    const FittedPrimitive* nearest = &fitted[0];
    for (const FittedPrimitive& fit : fitted) {
      if ((fit.shape.world_from_shape.translation - solid.world_from_shape.translation).norm() <
          (nearest->shape.world_from_shape.translation - solid.world_from_shape.translation).norm()) {
        nearest = &fit;
      }
    }
    EXPECT_EQ(nearest->shape.type, solid.type);
    EXPECT_LT((nearest->shape.world_from_shape.translation - solid.world_from_shape.translation).norm(), 0.004);
  }
}

TEST(EstimatePrimitiveShapes, FindsAndFitsEveryObjectOfAnAnalyticScene) {
  Rng rng(testing::TestSeed());
  PrimitiveScene scene;
  const double z = scene.table_height;
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  scene.objects.push_back(Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                                                    {-0.1, -0.08, z + 0.05}),
                                            {0.09, 0.06, 0.1}));
  scene.objects.push_back(Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.1, -0.06, z + 0.06}), 0.035, 0.12));
  scene.objects.push_back(Primitive::Cylinder(Rigid3d(lying, {0.05, 0.12, z + 0.03}), 0.03, 0.15));
  scene.objects.push_back(Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.12, 0.1, z + 0.03}), {0.12, 0.08, 0.06}));
  const PointCloud cloud = SampleScene(scene, 0.002, 0.001, rng);
  const std::vector<Rigid3d> poses = CirclePoses(scene, 24, 0.4, 0.35);
  const std::vector<Camera> cameras(poses.size(), Camera::Pinhole(640, 480, 600));
  const PrimitiveShapesResult result = EstimatePrimitiveShapes(cloud, cameras, poses, {}, {});
  ASSERT_TRUE(result.refinement.table);
  std::vector<Primitive> predicted;
  std::vector<std::vector<Eigen::Vector3d>> regions;
  for (const FittedPrimitive& p : result.primitives) {
    predicted.push_back(p.shape);
    regions.push_back(p.points);
  }
  const PrimitiveMetrics metrics =
      EvaluatePrimitives(scene.objects, predicted, regions, {}, result.refinement.table->plane);
  for (std::size_t k = 0; k < metrics.matches.size(); ++k) {
    const PrimitiveMatch& m = metrics.matches[k];
    SCOPED_TRACE(k);
    EXPECT_TRUE(m.detected);
    EXPECT_TRUE(m.type_correct);
    EXPECT_LT(m.add_s_m, 0.004);
  }
  EXPECT_EQ(metrics.num_detected, 4);
  EXPECT_EQ(metrics.num_false_positives, 0);
  EXPECT_EQ(metrics.type_accuracy, 1.0);
  EXPECT_GT(metrics.add_s.auc, 0.9);
  EXPECT_GT(metrics.segmentation.auc, 0.9);
}

// A squat can the views voted a cuboid and a flat box they voted a cylinder: each is fitted with the
// solid that explains its points, unless type_switch_margin is 1 (the class alone decides).
TEST(FitMergedObjects, TheSolidThatFitsAllThePointsDecidesTheType) {
  const double z = kTableZ;
  const TablePlane table = Table();
  const std::vector<Primitive> truth = {Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.1, 0, z + 0.03}), 0.04, 0.06),
                                        Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.1, 0, z + 0.02}), {0.12, 0.09, 0.04})};
  Rng rng(testing::TestSeed());
  std::vector<MergedObject> objects(2);
  for (int k = 0; k < 2; ++k) {
    objects[k].label = k == 0 ? PrimitiveClass::kCuboid : PrimitiveClass::kCylinder;
    objects[k].views = 10;
    const SurfaceSamples samples = SampleSurface(truth[k].ToMesh(128), 0.003, rng);
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      if (samples.points[i].z() < z + 1e-4) continue;  // the resting face
      objects[k].points.push_back(samples.points[i].cast<double>() + rng.NormalVector3(0.0005));
      objects[k].normals.push_back(samples.normals[i].cast<double>());
    }
  }
  PrimitiveShapesOptions options;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), table, options);
  ASSERT_EQ(fitted.size(), 2u);
  EXPECT_EQ(fitted[0].shape.type, Primitive::Type::kCylinder);
  EXPECT_EQ(fitted[0].label, PrimitiveClass::kCylinder);
  EXPECT_NEAR(fitted[0].shape.radius(), 0.04, 0.002);
  EXPECT_EQ(fitted[1].shape.type, Primitive::Type::kCuboid);
  EXPECT_EQ(fitted[1].label, PrimitiveClass::kCuboid);
  EXPECT_GT(fitted[1].score, 0.9);
  options.type_switch_margin = 1;
  for (const FittedPrimitive& fit : FitMergedObjects(objects, PointCloud(), table, options)) {
    EXPECT_EQ(fit.shape.type, fit.label == PrimitiveClass::kCuboid ? Primitive::Type::kCuboid : Primitive::Type::kCylinder);
    EXPECT_LT(fit.score, 0.9);
  }
}

// A box's face and its edges found again as an object of its own (a crease split it off in some
// views): a thin solid on the box's face, merged into the box, which is fitted again with all the
// points.
TEST(FitMergedObjects, AFaceSplitOffIsMergedBackIntoItsSolid) {
  const double z = kTableZ;
  const TablePlane table = Table();
  const Primitive box = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.02, -0.01, z + 0.05}), {0.12, 0.09, 0.1});
  Rng rng(testing::TestSeed());
  std::vector<MergedObject> objects(2);
  const SurfaceSamples samples = SampleSurface(box.ToMesh(), 0.003, rng);
  for (std::size_t i = 0; i < samples.points.size(); ++i) {
    const Eigen::Vector3d p = samples.points[i].cast<double>() + rng.NormalVector3(0.0005);
    if (samples.points[i].z() < z + 1e-4) continue;  // the resting face
    // Every other point of the face at +x and of its neighbours' strips within 15 mm goes to the
    // fragment, 2 mm off the surface: the outer layer of voxels where the cloud's points spread.
    const bool face = p.x() > 0.02 + 0.06 - 0.015 && i % 2 == 1;
    MergedObject& object = objects[face ? 1 : 0];
    object.points.push_back(face ? Eigen::Vector3d(p + 0.002 * samples.normals[i].cast<double>()) : p);
    object.normals.push_back(samples.normals[i].cast<double>());
  }
  for (MergedObject& object : objects) object.views = 10;
  PrimitiveShapesOptions options;
  options.merge_pieces = false;  // which would join them too: the fragment overlaps the box
  options.merge_fragments = false;
  options.drop_duplicates = false;
  FitCounts counts;
  ASSERT_EQ(FitMergedObjects(objects, PointCloud(), table, options, &counts).size(), 2u);
  EXPECT_EQ(counts.absorbed, 0);
  options.merge_fragments = true;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), table, options, &counts);
  ASSERT_EQ(fitted.size(), 1u);
  EXPECT_EQ(counts.absorbed, 1);
  EXPECT_EQ(fitted[0].shape.type, Primitive::Type::kCuboid);
  EXPECT_EQ(fitted[0].points.size(), objects[0].points.size() + objects[1].points.size());
  Eigen::Vector3d size = fitted[0].shape.size;
  if (size.x() < size.y()) std::swap(size.x(), size.y());
  EXPECT_LT((size - box.size).cwiseAbs().maxCoeff(), 0.003);
  EXPECT_LT((fitted[0].shape.world_from_shape.translation - box.world_from_shape.translation).norm(), 0.003);
  EXPECT_GT(fitted[0].score, 0.9);
}

// One can found twice, its copies 13 mm apart (two sheets of its surface in a noisy cloud), and
// two boxes touching 1 mm apart: the copy fewer views found goes, both boxes stay.
TEST(FitMergedObjects, OneObjectFoundTwiceKeepsOneSolid) {
  const double z = kTableZ;
  const TablePlane table = Table();
  const Primitive can = Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.16, 0.16, z + 0.065}), 0.045, 0.13);
  const Primitive left = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.1, 0, z + 0.04}), {0.1, 0.08, 0.08});
  const Primitive right = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.201, 0, z + 0.04}), {0.1, 0.08, 0.08});
  Rng rng(testing::TestSeed());
  const auto object_of = [&](const Primitive& solid, const Eigen::Vector3d& shift, PrimitiveClass label, int views) {
    MergedObject object;
    object.label = label;
    object.views = views;
    const SurfaceSamples samples = SampleSurface(solid.ToMesh(256), 0.003, rng);
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      if (samples.points[i].z() < z + 1e-4) continue;  // the resting face
      object.points.push_back(samples.points[i].cast<double>() + shift + rng.NormalVector3(0.0005));
      object.normals.push_back(samples.normals[i].cast<double>());
    }
    return object;
  };
  const std::vector<MergedObject> objects = {
      object_of(can, Eigen::Vector3d::Zero(), PrimitiveClass::kCylinder, 4),
      object_of(can, Eigen::Vector3d(0.002, -0.013, 0), PrimitiveClass::kCylinder, 5),
      object_of(left, Eigen::Vector3d::Zero(), PrimitiveClass::kCuboid, 8),
      object_of(right, Eigen::Vector3d::Zero(), PrimitiveClass::kCuboid, 8)};
  PrimitiveShapesOptions options;
  options.split_touching = false;
  options.drop_duplicates = false;
  FitCounts counts;
  ASSERT_EQ(FitMergedObjects(objects, PointCloud(), table, options, &counts).size(), 4u);
  options.drop_duplicates = true;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), table, options, &counts);
  EXPECT_EQ(counts.duplicates, 1);
  ASSERT_EQ(fitted.size(), 3u);
  int cans = 0;
  for (const FittedPrimitive& fit : fitted) {
    if (fit.shape.type != Primitive::Type::kCylinder) continue;
    ++cans;
    EXPECT_EQ(fit.views, 5);  // the copy more views found
    EXPECT_NEAR(fit.shape.world_from_shape.translation.y(), 0.16 - 0.013, 0.003);
  }
  EXPECT_EQ(cans, 1);
}

// Two touching cans and a box beside them, merged by the views into one object: split at the
// footprint's necks into three solids, each fitted to its own points; without the split, the blob
// has no solid.
TEST(FitMergedObjects, TouchingObjectsMergedByTheViewsAreSplit) {
  const double z = kTableZ;
  const std::vector<Primitive> truth = {
      Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0, 0, z + 0.05}), 0.03, 0.1),
      Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0.061, 0.01, z + 0.04}), 0.028, 0.08),
      Primitive::Cuboid(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())), {-0.02, 0.085, z + 0.025}),
                        {0.1, 0.05, 0.05})};
  const std::vector<MergedObject> objects = {OneMergedObject(truth)};
  PrimitiveShapesOptions options;
  options.split_touching = false;
  FitCounts counts;
  EXPECT_TRUE(FitMergedObjects(objects, PointCloud(), Table(), options, &counts).empty());
  EXPECT_EQ(counts.rejected, 1);
  options.split_touching = true;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), Table(), options, &counts);
  EXPECT_EQ(counts.split, 1);
  EXPECT_EQ(counts.rejected, 0);
  ASSERT_EQ(fitted.size(), 3u);
  ExpectEachSolidFitted(fitted, truth);
}

// A box end-on against a can of its height: no neck, and one box explains much of both (the
// can's top and the side facing away), so the blob has a solid, but one that fits it poorly;
// under notch_cut_max_score it is cut at the notches into the box and the can.
TEST(FitMergedObjects, APoorlyFittingSolidIsCutAtTheNotches) {
  const double z = kTableZ, radius = 0.0345, length = 0.113;
  const std::vector<Primitive> truth = {
      Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0, 0, z + 0.0375}), radius, 0.075),
      Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {radius + 0.001 + length / 2, 0.004, z + 0.0355}),
                        {length, 0.043, 0.071})};
  const std::vector<MergedObject> objects = {OneMergedObject(truth)};
  PrimitiveShapesOptions options;
  options.notch_cut_max_score = 0;  // blobs only
  const std::vector<FittedPrimitive> whole = FitMergedObjects(objects, PointCloud(), Table(), options);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_LT(whole[0].score, PrimitiveShapesOptions().notch_cut_max_score);
  FitCounts counts;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), Table(), {}, &counts);
  EXPECT_EQ(counts.split, 1);
  ASSERT_EQ(fitted.size(), 2u);
  ExpectEachSolidFitted(fitted, truth);
}

// A bottle lying on the table, seen in two pieces (the views merged its two ends as objects of
// their own, 2 cm of its side between them unseen), and two upright cans of one radius side by
// side: the pieces become one cylinder of the bottle's length, the cans stay two.
TEST(FitMergedObjects, PiecesOfOneLyingCylinderAreJoined) {
  const double z = kTableZ, radius = 0.024, length = 0.133;
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()));
  const Primitive bottle = Primitive::Cylinder(Rigid3d(lying, {0.05, -0.1, z + radius}), radius, length);
  const Eigen::Vector3d axis = lying * Eigen::Vector3d::UnitZ();
  const std::vector<Primitive> cans = {Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.1, 0.1, z + 0.05}), 0.03, 0.1),
                                       Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {-0.039, 0.1, z + 0.05}), 0.03, 0.1)};
  std::vector<MergedObject> objects;
  const MergedObject whole = OneMergedObject({bottle});
  objects.resize(2);
  for (std::size_t i = 0; i < whole.points.size(); ++i) {
    const double along = axis.dot(whole.points[i] - bottle.world_from_shape.translation);
    if (std::abs(along - 0.015) < 0.01) continue;  // unseen
    MergedObject& piece = objects[along < 0.015 ? 0 : 1];
    piece.points.push_back(whole.points[i]);
    piece.normals.push_back(whole.normals[i]);
  }
  for (MergedObject& piece : objects) {
    piece.label = PrimitiveClass::kCylinder;
    piece.views = 20;
  }
  for (const Primitive& can : cans) {
    objects.push_back(OneMergedObject({can}));
    objects.back().label = PrimitiveClass::kCylinder;
  }
  PrimitiveShapesOptions options;
  options.merge_pieces = false;
  FitCounts counts;
  ASSERT_EQ(FitMergedObjects(objects, PointCloud(), Table(), options, &counts).size(), 4u);
  EXPECT_EQ(counts.pieces, 0);
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), Table(), {}, &counts);
  EXPECT_EQ(counts.pieces, 1);
  ASSERT_EQ(fitted.size(), 3u);
  ExpectEachSolidFitted(fitted, {bottle, cans[0], cans[1]});
  for (const FittedPrimitive& fit : fitted) {
    if (std::abs((fit.shape.world_from_shape.rotation * Eigen::Vector3d::UnitZ()).z()) > 0.5) continue;  // a can
    EXPECT_NEAR(fit.shape.radius(), radius, 0.002);
    EXPECT_NEAR(fit.shape.size.z(), length, 0.006);
    EXPECT_EQ(fit.points.size(), objects[0].points.size() + objects[1].points.size());
  }
}

// A 3 x 3 cm patch of points that a cylinder over 20 cm across fits well (a sliver of a halo):
// rejected, as no solid that much larger than its points is what they show.
TEST(FitMergedObjects, ASolidFarLargerThanItsPointsIsRejected) {
  const Primitive disc = Primitive::Cylinder(Rigid3d({1, 0, 0, 0}, {0, 0, kTableZ + 0.05}), 0.2, 0.1);
  const MergedObject whole = OneMergedObject({disc});
  MergedObject strip;
  strip.label = PrimitiveClass::kCylinder;
  strip.views = 20;
  for (std::size_t i = 0; i < whole.points.size(); ++i) {
    if (whole.points[i].x() < 0.19 || std::abs(whole.points[i].y()) > 0.015) continue;
    if (std::abs(whole.points[i].z() - kTableZ - 0.05) > 0.015) continue;
    strip.points.push_back(whole.points[i]);
    strip.normals.push_back(whole.normals[i]);
  }
  PrimitiveShapesOptions options;
  options.max_size_to_points = 1e9;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects({strip}, PointCloud(), Table(), options);
  ASSERT_EQ(fitted.size(), 1u);
  EXPECT_GT(fitted[0].shape.radius(), 0.1);
  FitCounts counts;
  EXPECT_TRUE(FitMergedObjects({strip}, PointCloud(), Table(), {}, &counts).empty());
  EXPECT_EQ(counts.rejected, 1);
}

// What the cameras saw of a box at the table's edge: a 4.8 x 3.5 cm face and a few millimetres
// around it. Its cuboid is a sliver, no solid the cloud measured: rejected.
TEST(FitMergedObjects, ASolidThinnerThanTheCloudCanMeasureIsRejected) {
  MergedObject face =
      OneMergedObject({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0, 0, kTableZ + 0.0175}), {0.048, 0.003, 0.035})});
  face.label = PrimitiveClass::kCuboid;
  PrimitiveShapesOptions options;
  options.min_size_m = 0;
  const std::vector<FittedPrimitive> fitted = FitMergedObjects({face}, PointCloud(), Table(), options);
  ASSERT_EQ(fitted.size(), 1u);
  EXPECT_LT(fitted[0].shape.size.minCoeff(), 0.01);
  FitCounts counts;
  EXPECT_TRUE(FitMergedObjects({face}, PointCloud(), Table(), {}, &counts).empty());
  EXPECT_EQ(counts.rejected, 1);
}

// A flat box found as two objects that share 4 cm of its 16 (two views' segments met in its
// middle), and two boxes of its height touching 1 mm apart: the overlapping solids, which cannot
// both be objects, become one box; the touching ones stay two.
TEST(FitMergedObjects, OverlappingSolidsAreJoined) {
  const double z = kTableZ;
  const Primitive flat = Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {-0.1, 0, z + 0.0125}), {0.16, 0.12, 0.025});
  const std::vector<Primitive> pair = {
      Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.06, 0.1, z + 0.0125}), {0.1, 0.08, 0.025}),
      Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.161, 0.1, z + 0.0125}), {0.1, 0.08, 0.025})};
  const MergedObject whole = OneMergedObject({flat});
  std::vector<MergedObject> objects(2);
  for (std::size_t i = 0; i < whole.points.size(); ++i) {
    const double x = whole.points[i].x() - flat.world_from_shape.translation.x();
    for (int k = 0; k < 2; ++k) {
      if (k == 0 ? x > 0.02 : x < -0.02) continue;
      objects[k].points.push_back(whole.points[i]);
      objects[k].normals.push_back(whole.normals[i]);
    }
  }
  for (const Primitive& box : pair) objects.push_back(OneMergedObject({box}));
  for (MergedObject& object : objects) object.views = 20;
  PrimitiveShapesOptions options;
  options.merge_pieces = false;
  FitCounts counts;
  ASSERT_EQ(FitMergedObjects(objects, PointCloud(), Table(), options, &counts).size(), 4u);
  const std::vector<FittedPrimitive> fitted = FitMergedObjects(objects, PointCloud(), Table(), {}, &counts);
  EXPECT_EQ(counts.pieces, 1);
  ASSERT_EQ(fitted.size(), 3u);
  ExpectEachSolidFitted(fitted, {flat, pair[0], pair[1]});
  for (const FittedPrimitive& fit : fitted) {
    if ((fit.shape.world_from_shape.translation - flat.world_from_shape.translation).norm() > 0.02) continue;
    Eigen::Vector3d size = fit.shape.size;
    if (size.x() < size.y()) std::swap(size.x(), size.y());
    EXPECT_LT((size - flat.size).cwiseAbs().maxCoeff(), 0.004);
  }
}

}  // namespace
}  // namespace mvf
