#include "mvf/recon/camera_mask.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mvf/util/random.h"

namespace mvf {
namespace {

cv::Mat RandomDescriptor(Rng& rng) {
  cv::Mat descriptor(1, 128, CV_16S);
  for (int d = 0; d < 128; ++d) descriptor.at<std::int16_t>(d) = static_cast<std::int16_t>(rng.UniformInt(0, 120));
  return descriptor;
}

void AddKeypoint(FrameFeatures* features, const Eigen::Vector2d& pixel, const cv::Mat& descriptor) {
  features->keypoints.push_back(pixel);
  features->descriptors.push_back(descriptor);
  features->inverse_norms.push_back(static_cast<float>(1 / cv::norm(descriptor)));
  features->colors.emplace_back(0.5f, 0.5f, 0.5f);
}

// Frames on an arc 0.5 m from the scene's centre, looking at it: 300 scene points (each with its
// own descriptor in every frame), and 40 features of a "gripper" at the same pixels with the same
// descriptors in every frame, in the lower-left corner ([20, 140] x [380, 470]); in frames 8-11
// also a "backdrop" at the top right ([500, 620] x [10, 90]).
struct ArcScene {
  Camera camera = Camera::Pinhole(640, 480, 600);
  std::vector<Rigid3d> world_from_camera;
  std::vector<FrameFeatures> features;
  std::vector<ImagePair> pairs;
};

ArcScene MakeArcScene() {
  ArcScene scene;
  Rng rng(11);
  const int frames = 16;
  for (int f = 0; f < frames; ++f) {
    const double angle = (f - frames / 2) * 4.0 * M_PI / 180;  // 4 deg apart, 3.5 cm at 0.5 m
    const Eigen::Vector3d centre(0.5 * std::sin(angle), 0, -0.5 * std::cos(angle));
    // Looking at the origin: the camera's z towards it, turned about y by -angle.
    scene.world_from_camera.push_back(Rigid3d::FromRotationVector(Eigen::Vector3d(0, -angle, 0), centre));
  }
  std::vector<Eigen::Vector3d> points;
  std::vector<cv::Mat> point_descriptors;
  for (int k = 0; k < 300; ++k) {
    points.emplace_back(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.12, 0.12), rng.Uniform(-0.05, 0.1));
    point_descriptors.push_back(RandomDescriptor(rng));
  }
  std::vector<Eigen::Vector2d> gripper, backdrop;
  std::vector<cv::Mat> gripper_descriptors, backdrop_descriptors;
  for (int k = 0; k < 40; ++k) {
    gripper.emplace_back(rng.Uniform(20, 140), rng.Uniform(380, 470));
    gripper_descriptors.push_back(RandomDescriptor(rng));
    backdrop.emplace_back(rng.Uniform(500, 620), rng.Uniform(10, 90));
    backdrop_descriptors.push_back(RandomDescriptor(rng));
  }
  scene.features.resize(frames);
  for (int f = 0; f < frames; ++f) {
    const Rigid3d camera_from_world = scene.world_from_camera[f].Inverse();
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d p = camera_from_world * points[k];
      const Eigen::Vector2d pixel = scene.camera.Project(p);
      if (scene.camera.InImage(pixel)) AddKeypoint(&scene.features[f], pixel, point_descriptors[k]);
    }
    for (int k = 0; k < 40; ++k) {
      AddKeypoint(&scene.features[f], gripper[k] + Eigen::Vector2d(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3)),
                  gripper_descriptors[k]);
      if (f >= 8 && f < 12) AddKeypoint(&scene.features[f], backdrop[k], backdrop_descriptors[k]);
    }
  }
  for (int f = 0; f < frames; ++f) {
    for (int g = f + 1; g < std::min(frames, f + 4); ++g) scene.pairs.push_back({f, g, 0.5});
  }
  return scene;
}

TEST(FindRigidToCamera, MasksWhatStaysInPlaceAndInTheFramesThatSeeIt) {
  const ArcScene scene = MakeArcScene();
  CameraMaskOptions options;
  options.min_pairs = 3;
  const CameraMaskResult found = FindRigidToCamera(scene.features, scene.camera, scene.world_from_camera, scene.pairs, options);
  ASSERT_FALSE(found.masks.Empty());
  const cv::Mat& mask = found.masks.capture;
  EXPECT_EQ(mask.at<std::uint8_t>(420, 80), 0);   // the gripper
  EXPECT_EQ(mask.at<std::uint8_t>(50, 560), 0);   // the backdrop
  EXPECT_EQ(mask.at<std::uint8_t>(240, 320), 255);  // the scene
  EXPECT_LT(found.masks.MaskedShare(), 0.15);
  // The backdrop only in the frames that see it; the gripper in all.
  EXPECT_EQ(found.masks.Frame(2).at<std::uint8_t>(420, 80), 0);
  EXPECT_EQ(found.masks.Frame(2).at<std::uint8_t>(50, 560), 255);
  EXPECT_EQ(found.masks.Frame(9).at<std::uint8_t>(50, 560), 0);
  // No scene point is masked.
  for (int f = 0; f < 16; ++f) {
    const cv::Mat frame = found.masks.Frame(f);
    const FrameFeatures kept = FeaturesInMask(scene.features[f], frame);
    int scene_points = 0;
    for (const Eigen::Vector2d& k : scene.features[f].keypoints) scene_points += k.y() < 370 && k.x() > 150 && k.x() < 490;
    int kept_scene = 0;
    for (const Eigen::Vector2d& k : kept.keypoints) kept_scene += k.y() < 370 && k.x() > 150 && k.x() < 490;
    EXPECT_EQ(kept_scene, scene_points) << "frame " << f;
    for (const Eigen::Vector2d& k : kept.keypoints) EXPECT_FALSE(k.x() < 150 && k.y() > 370) << "frame " << f;
  }
}

// Frames of the arc scene as images: the scene a texture that changes from frame to frame, the
// gripper a disc of fixed texture (centre (80, 425), radius 35) under an exposure that changes by
// up to 8%, the backdrop a fixed texture over its corner in frames 8-11. The cells found from the
// features are cut to the disc and the backdrop's corner, with the margin around them.
TEST(TrimToConstantPixels, CutsTheCellsToThePixelsOfTheRig) {
  const ArcScene scene = MakeArcScene();
  CameraMaskOptions options;
  options.min_pairs = 3;
  CameraMaskResult found = FindRigidToCamera(scene.features, scene.camera, scene.world_from_camera, scene.pairs, options);
  ASSERT_FALSE(found.masks.Empty());
  const cv::Rect lower_left(0, 300, 300, 180);
  const int cells_there = cv::countNonZero(found.masks.capture(lower_left) == 0);
  ASSERT_EQ(found.masks.capture.at<std::uint8_t>(375, 150), 0);  // in the cells, 86 px from the disc's centre
  Rng rng(5);
  auto texture = [&](int cells) {
    cv::Mat coarse(480 / cells, 640 / cells, CV_8UC3), fine;
    cv::randu(coarse, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::resize(coarse, fine, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    return fine;
  };
  cv::setRNGSeed(5);
  const cv::Mat rig_texture = texture(8) * 0.4 + cv::Scalar::all(40), backdrop = texture(4) * 0.3;
  cv::Mat disc(480, 640, CV_8U, cv::Scalar(0));
  cv::circle(disc, {80, 425}, 35, cv::Scalar(255), cv::FILLED);
  cv::Mat corner(480, 640, CV_8U, cv::Scalar(0));
  corner(cv::Rect(490, 0, 150, 100)).setTo(255);
  std::vector<cv::Mat> images;
  for (int f = 0; f < 16; ++f) {
    cv::Mat image = texture(8);
    cv::Mat rig = rig_texture * rng.Uniform(0.92, 1.08);
    rig.copyTo(image, disc);
    if (f >= 8 && f < 12) backdrop.copyTo(image, corner);
    images.push_back(image);
  }
  TrimToConstantPixels(images, scene.camera, options, &found.masks);
  const cv::Mat& mask = found.masks.capture;
  // The whole disc in every frame, and no more than the margin around it.
  const double grown_disc = M_PI * std::pow(35 + options.trim_margin_px, 2);
  EXPECT_LT(cv::countNonZero(mask(lower_left) == 0), 1.1 * grown_disc);
  EXPECT_GT(cells_there, 2 * grown_disc);
  for (const int f : {0, 9, 15}) {
    const cv::Mat frame = found.masks.Frame(f);
    EXPECT_EQ(cv::countNonZero(frame & disc), 0) << "frame " << f;
  }
  EXPECT_EQ(mask.at<std::uint8_t>(375, 150), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(425, 80 + 35 + 2 * options.trim_margin_px), 255);
  // The backdrop in the frames that see it.
  EXPECT_EQ(found.masks.Frame(9).at<std::uint8_t>(50, 560), 0);
  EXPECT_EQ(found.masks.Frame(2).at<std::uint8_t>(50, 560), 255);
}

TEST(FindRigidToCamera, FindsNothingInAScene) {
  ArcScene scene = MakeArcScene();
  for (FrameFeatures& f : scene.features) {
    FrameFeatures scene_only;
    for (std::size_t k = 0; k < f.keypoints.size(); ++k) {
      if (f.keypoints[k].x() < 150 && f.keypoints[k].y() > 370) continue;
      if (f.keypoints[k].x() > 490 && f.keypoints[k].y() < 100) continue;
      AddKeypoint(&scene_only, f.keypoints[k], f.descriptors.row(static_cast<int>(k)));
    }
    f = scene_only;
  }
  const CameraMaskResult found = FindRigidToCamera(scene.features, scene.camera, scene.world_from_camera, scene.pairs, {});
  EXPECT_TRUE(found.masks.Empty());
  EXPECT_EQ(found.rigid_cells, 0);
  EXPECT_GT(found.pairs_used, 30);
}

// A match that stays in place where the arm moved the camera 10 cm about the scene goes; one that
// moved stays.
TEST(DropStaticMatches, DropsMatchesThatStayedWhereTheSceneMoved) {
  const ArcScene scene = MakeArcScene();
  const FrameFeatures &a = scene.features[0], &b = scene.features[3];
  // Keypoint indexes: the gripper's are the last 40 of each frame; the first scene point seen in
  // both is found by its descriptor.
  const int gripper_a = static_cast<int>(a.keypoints.size()) - 40, gripper_b = static_cast<int>(b.keypoints.size()) - 40;
  std::vector<std::pair<int, int>> matches = {{gripper_a, gripper_b}, {0, 0}};
  ASSERT_EQ(cv::norm(a.descriptors.row(0), b.descriptors.row(0)), 0);  // the same scene point
  DropStaticMatches(a, b, scene.camera, scene.world_from_camera[0], scene.world_from_camera[3], 0.5, {}, &matches);
  EXPECT_EQ(matches, (std::vector<std::pair<int, int>>{{0, 0}}));
}

}  // namespace
}  // namespace mvf
