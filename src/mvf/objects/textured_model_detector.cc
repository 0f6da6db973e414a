#include "mvf/objects/textured_model_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/geometry/pnp.h"
#include "mvf/render/render_scene.h"
#include "mvf/render/renderer.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(TexturedModelDetectorOptions, template_views, template_size_px, template_fill, max_template_features, max_image_features, sift_contrast_threshold, sift_max_image_size, ratio, distinct_point_m, flann_checks, ransac_reprojection_px, ransac_iterations, min_inliers, confidence_inliers, max_instances, seed)

bool TexturedModelDetectorOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("template_views", template_views, 4, 1000)
      .InRange("template_size_px", template_size_px, 64, 2048)
      .InOpenClosed("template_fill", template_fill, 0.0, 1.0)
      .InRange("max_template_features", max_template_features, 10, 10000)
      .InRange("max_image_features", max_image_features, 100, 50000)
      .InOpenClosed("sift_contrast_threshold", sift_contrast_threshold, 0.0, 0.2)
      .That(sift_max_image_size == 0 || (sift_max_image_size >= 320 && sift_max_image_size <= 16384),
            "sift_max_image_size", sift_max_image_size, "must be 0 or in [320, 16384]")
      .InRange("ratio", ratio, 0.5, 1.0)
      .AtLeast("distinct_point_m", distinct_point_m, 0)
      .InRange("flann_checks", flann_checks, 1, 4096)
      .Greater("ransac_reprojection_px", ransac_reprojection_px, 0)
      .InRange("ransac_iterations", ransac_iterations, 10, 100000)
      .InRange("min_inliers", min_inliers, 6, 10000)
      .InOpenClosed("confidence_inliers", confidence_inliers, 0.0, 1000.0)
      .InRange("max_instances", max_instances, 1, 20);
}

namespace {

// The features of a SIFT pass that `request` asks for, with RootSIFT descriptors (L1-normalised,
// square rooted: Euclidean distance then compares like the Hellinger kernel, which matches
// better).
// Reference: Arandjelovic, Zisserman, Three things everyone should know to improve object
// retrieval, CVPR 2012.
void RootSift(const SiftFeatures& sift, const SiftRequest& request, std::vector<cv::KeyPoint>* keypoints,
              cv::Mat* descriptors) {
  const std::vector<int> selected = SelectSift(sift, request);
  keypoints->clear();
  descriptors->create(static_cast<int>(selected.size()), sift.descriptors.cols, CV_32F);
  for (std::size_t k = 0; k < selected.size(); ++k) {
    keypoints->push_back(sift.keypoints[selected[k]]);
    const std::uint8_t* in = sift.descriptors.ptr<std::uint8_t>(selected[k]);
    float* row = descriptors->ptr<float>(static_cast<int>(k));
    float l1 = 0;
    for (int c = 0; c < descriptors->cols; ++c) l1 += in[c];
    const float scale = l1 > 0 ? 1.0f / l1 : 0.0f;
    for (int c = 0; c < descriptors->cols; ++c) row[c] = std::sqrt(in[c] * scale);
  }
}

// Unit directions spread evenly over the sphere (a Fibonacci lattice).
std::vector<Eigen::Vector3d> SphereDirections(int n) {
  std::vector<Eigen::Vector3d> directions;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n;
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return directions;
}

struct TemplateFeatures {
  cv::Mat descriptors;
  std::vector<Eigen::Vector3f> points;  // object frame
};

// One template: the model rendered from `direction`, its features whose 5 x 5 neighbourhood is on
// the object and free of depth steps (silhouette and self-occlusion features would not repeat in a
// real image), each with the model point under it.
TemplateFeatures RenderTemplate(const RenderScene& scene, const ObjectModel& model, const Eigen::Vector3d& direction,
                                const TexturedModelDetectorOptions& options) {
  const Eigen::Vector3d centre = model.cuboid.center();
  const double radius = 0.5 * model.cuboid.diagonal().norm();
  const Camera camera = Camera::Pinhole(options.template_size_px, options.template_size_px, options.template_size_px);
  const double distance = camera.fx * radius / (0.5 * options.template_fill * options.template_size_px);
  const Eigen::Vector3d up = std::abs(direction.z()) > 0.95 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Rigid3d object_from_camera = LookAt(centre + distance * direction, centre, up);
  RenderOptions render;
  render.direction_to_light = direction;  // a light at the camera
  render.shadows = false;
  render.ambient = 0.35;
  render.light_intensity = 0.75;
  const RenderedView view = RenderView(scene, camera, object_from_camera, render);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  const SiftRequest request{options.max_template_features, options.sift_contrast_threshold};
  cv::Mat bytes;
  view.color.convertTo(bytes, CV_8UC3, 255.0);
  RootSift(DetectSift(bytes, request), request, &keypoints, &descriptors);
  TemplateFeatures features;
  const double max_step = 0.1 * radius;
  for (std::size_t k = 0; k < keypoints.size(); ++k) {
    const int u = cvRound(keypoints[k].pt.x), v = cvRound(keypoints[k].pt.y);
    if (u < 2 || v < 2 || u >= camera.width - 2 || v >= camera.height - 2) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (int dv = -2; dv <= 2; ++dv) {
      for (int du = -2; du <= 2; ++du) {
        const double z = view.depth.at<float>(v + dv, u + du);
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
    }
    if (lo <= 0 || hi - lo > max_step) continue;
    const double z = view.depth.at<float>(v, u);
    const Eigen::Vector3d p_in_camera = z * camera.PixelToRay(Eigen::Vector2d(keypoints[k].pt.x, keypoints[k].pt.y));
    features.points.push_back((object_from_camera * p_in_camera).cast<float>());
    features.descriptors.push_back(descriptors.row(static_cast<int>(k)));
  }
  return features;
}

}  // namespace

struct TexturedModelDetector::Database {
  cv::Mat descriptors;                  // CV_32F, one RootSIFT row per template feature, all objects
  std::vector<int> object;              // model index per row
  std::vector<Eigen::Vector3f> points;  // model point per row, object frame
  std::unique_ptr<cv::flann::Index> index;
};

TexturedModelDetector::TexturedModelDetector(const std::vector<ObjectModel>& models,
                                             const TexturedModelDetectorOptions& options)
    : models_(models), options_(options), database_(std::make_unique<Database>()) {
  THROW_CHECK_OPTIONS(options);
  const Timer timer;
  const std::vector<Eigen::Vector3d> directions = SphereDirections(options.template_views);
  std::vector<std::unique_ptr<RenderScene>> scenes;
  for (const ObjectModel& model : models_) {
    scenes.push_back(std::make_unique<RenderScene>());
    scenes.back()->AddMesh(model.mesh, {1, 1, false});
    scenes.back()->Commit();
  }
  const std::size_t num_views = directions.size();
  std::vector<TemplateFeatures> templates(models_.size() * num_views);
  tbb::parallel_for(std::size_t{0}, templates.size(), [&](std::size_t i) {
    const std::size_t m = i / num_views;
    templates[i] = RenderTemplate(*scenes[m], models_[m], directions[i % num_views], options_);
  });
  for (std::size_t i = 0; i < templates.size(); ++i) {
    if (templates[i].descriptors.empty()) continue;
    database_->descriptors.push_back(templates[i].descriptors);
    database_->points.insert(database_->points.end(), templates[i].points.begin(), templates[i].points.end());
    database_->object.insert(database_->object.end(), templates[i].points.size(), static_cast<int>(i / num_views));
  }
  if (database_->descriptors.rows > 0) {
    // The randomised kd-trees draw from this thread's OpenCV RNG: seeded, they are reproducible.
    cvflann::seed_random(static_cast<unsigned>(options_.seed));
    database_->index = std::make_unique<cv::flann::Index>(database_->descriptors, cv::flann::KDTreeIndexParams(4));
  }
  template_s_ = timer.ElapsedSeconds();
}

TexturedModelDetector::~TexturedModelDetector() = default;

int TexturedModelDetector::NumTemplateFeatures() const { return database_->descriptors.rows; }

std::vector<CuboidDetection> TexturedModelDetector::Detect(std::size_t /*frame*/, const cv::Mat& image,
                                                           const Camera& camera, const SiftFeatures* sift) const {
  THROW_CHECK(image.type() == CV_8UC3);
  std::vector<CuboidDetection> detections;
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  const SiftRequest request = options_.ImageSift();
  const bool shared = sift != nullptr && sift->request.Covers(request);
  const SiftFeatures own = shared ? SiftFeatures() : DetectSift(image, request);
  RootSift(shared ? *sift : own, request, &keypoints, &descriptors);
  if (descriptors.rows == 0 || !database_->index) return detections;
  const int neighbours = std::min(8, database_->descriptors.rows);
  cv::Mat indices, distances;
  database_->index->knnSearch(descriptors, indices, distances, neighbours, cv::flann::SearchParams(options_.flann_checks));
  // Matches per object (image pixel and model point) that pass the ratio test.
  std::vector<std::vector<cv::Point2f>> image_points(models_.size());
  std::vector<std::vector<cv::Point3f>> model_points(models_.size());
  for (int q = 0; q < descriptors.rows; ++q) {
    const int best = indices.at<int>(q, 0);
    if (best < 0) continue;
    const float best_distance = std::sqrt(distances.at<float>(q, 0));  // FLANN gives squared L2
    bool distinctive = true;
    for (int j = 1; j < neighbours; ++j) {
      const int other = indices.at<int>(q, j);
      if (other < 0) break;
      if (database_->object[other] == database_->object[best] &&
          (database_->points[other] - database_->points[best]).norm() <= options_.distinct_point_m) {
        continue;  // the same model point seen in another template
      }
      distinctive = best_distance < options_.ratio * std::sqrt(distances.at<float>(q, j));
      break;
    }
    if (!distinctive) continue;
    const int m = database_->object[best];
    image_points[m].push_back(keypoints[q].pt);
    const Eigen::Vector3f& p = database_->points[best];
    model_points[m].emplace_back(p.x(), p.y(), p.z());
  }
  PnpRansacOptions pnp;
  pnp.threshold_px = options_.ransac_reprojection_px;
  pnp.iterations = options_.ransac_iterations;
  pnp.min_inliers = options_.min_inliers;
  for (std::size_t m = 0; m < models_.size(); ++m) {
    std::vector<cv::Point2f> pixels = image_points[m];
    std::vector<cv::Point3f> points = model_points[m];
    for (int instance = 0; instance < options_.max_instances && static_cast<int>(pixels.size()) >= options_.min_inliers;
         ++instance) {
      const std::optional<PnpRansacResult> found = SolvePnpRansac(points, pixels, camera, pnp);
      if (!found) break;
      const std::vector<int>& inliers = found->inliers;
      const Rigid3d& camera_from_object = found->camera_from_points;
      const Eigen::Vector3d centre = camera_from_object * models_[m].keypoints[8];
      // The projected cuboid: the detection, and the region whose matches this instance explains.
      CuboidDetection detection;
      detection.object = models_[m].name;
      std::vector<cv::Point2f> hull_points;
      const double confidence = 1 - std::exp(-static_cast<double>(inliers.size()) / options_.confidence_inliers);
      for (int k = 0; k < kNumCuboidKeypoints; ++k) {
        const Eigen::Vector3d p = camera_from_object * models_[m].keypoints[k];
        if (p.z() <= 1e-3) continue;
        const Eigen::Vector2d pixel = camera.Project(p);
        hull_points.emplace_back(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
        // Far outside the image the distortion model means nothing.
        if (std::abs(pixel.x() - camera.cx) > camera.width || std::abs(pixel.y() - camera.cy) > camera.height) continue;
        detection.keypoints_px[k] = pixel;
        detection.confidence[k] = confidence;
      }
      const bool plausible = centre.z() > 0.05 && detection.NumPresent() >= 4;
      if (plausible) detections.push_back(detection);
      // Drop this instance's inliers and every match inside its projected cuboid, then look again.
      std::vector<cv::Point2f> hull;
      if (hull_points.size() >= 3) cv::convexHull(hull_points, hull);
      std::vector<bool> drop(pixels.size(), false);
      for (int i : inliers) drop[i] = true;
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        if (!drop[i] && hull.size() >= 3 && cv::pointPolygonTest(hull, pixels[i], false) >= 0) drop[i] = true;
      }
      std::vector<cv::Point2f> kept_pixels;
      std::vector<cv::Point3f> kept_points;
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        if (drop[i]) continue;
        kept_pixels.push_back(pixels[i]);
        kept_points.push_back(points[i]);
      }
      pixels = std::move(kept_pixels);
      points = std::move(kept_points);
    }
  }
  return detections;
}

}  // namespace mvf
