#include "mvf/objects/object_poses.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "mvf/geometry/primitive.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(ObjectPosesOptions, detector, detection, fusion, shape, table_margin_m)

bool ObjectPosesOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(detector == "combined" || detector == "keypoints" || detector == "shape", "detector", detector,
            "must be \"combined\", \"keypoints\" or \"shape\"")
      .Part("detection", detection)
      .Part("fusion", fusion)
      .Part("shape", shape)
      .AtLeast("table_margin_m", table_margin_m, 0.0);
}

std::vector<FusedObject> CombineObjects(const std::vector<FusedObject>& fused, const std::vector<FusedObject>& by_shape,
                                        const std::vector<ObjectModel>& models, double max_overlap) {
  const auto solid = [&](const FusedObject& object) {
    const ObjectModel* model = FindObjectModel(models, object.name);
    THROW_CHECK_MSG(model != nullptr, << "no model named " << object.name);
    return model->CuboidSolid(object.world_from_object);
  };
  std::vector<FusedObject> objects = fused;
  std::vector<Primitive> solids;
  for (const FusedObject& object : fused) solids.push_back(solid(object));
  for (const FusedObject& candidate : by_shape) {
    const Primitive candidate_solid = solid(candidate);
    if (OverlapsAny(candidate_solid, solids, max_overlap)) continue;
    objects.push_back(candidate);
    objects.back().source = "shape";
    solids.push_back(candidate_solid);
  }
  return objects;
}

std::vector<FusedObject> OnTheTable(const std::vector<FusedObject>& objects, const std::vector<ObjectModel>& models,
                                    const TablePlane& table, double margin, std::vector<FusedObject>* off_table) {
  std::vector<FusedObject> on;
  for (const FusedObject& object : objects) {
    const ObjectModel* model = FindObjectModel(models, object.name);
    THROW_CHECK_MSG(model != nullptr, << "no model named " << object.name);
    const Eigen::Vector3d centre = object.world_from_object * model->cuboid.center();
    if (table.Height(centre) > 0 && table.OverTable(centre, margin)) {
      on.push_back(object);
    } else {
      off_table->push_back(object);
    }
  }
  return on;
}

std::string ObjectPosesResult::BriefReport() const {
  std::size_t count = 0;
  for (const auto& frame : detections) count += frame.size();
  std::ostringstream out;
  out << objects.size() << " objects";
  if (!detector.empty()) {
    out << "; " << count << " detections (" << detector << ", setup " << setup_s << " s, " << detection_s << " s";
    if (frames_beforehand > 0) out << ", " << frames_beforehand << " frames detected in beforehand";
    out << "), " << fusion.BriefReport();
  }
  if (shape.seconds > 0) out << "; " << shape.BriefReport();
  if (!off_table.empty()) out << "; " << off_table.size() << " off the table, not reported";
  return out.str();
}

std::vector<CuboidDetection> WithoutMaskedDetections(std::vector<CuboidDetection> detections, const cv::Mat& camera_mask) {
  if (camera_mask.empty()) return detections;
  THROW_CHECK(camera_mask.type() == CV_8U);
  const auto masked = [&](const CuboidDetection& detection) {
    int inside = 0, on_mask = 0;
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (!detection.Has(k)) continue;
      // Pixel centres at integers (geometry/camera.h).
      const int x = static_cast<int>(std::lround(detection.keypoints_px[k].x()));
      const int y = static_cast<int>(std::lround(detection.keypoints_px[k].y()));
      if (x < 0 || y < 0 || x >= camera_mask.cols || y >= camera_mask.rows) continue;
      ++inside;
      on_mask += camera_mask.at<std::uint8_t>(y, x) == 0;
    }
    return 2 * on_mask > inside;
  };
  detections.erase(std::remove_if(detections.begin(), detections.end(), masked), detections.end());
  return detections;
}

PreparedKeypoints PrepareKeypoints(const Capture& capture, const std::vector<ObjectModel>& models,
                                   const std::vector<cv::Mat>& images, const ObjectPosesOptions& options,
                                   const SharedSift* sift, const std::atomic<bool>& stop) {
  PreparedKeypoints prepared;
  prepared.detector = options.detection.Make(capture, models);
  const std::optional<SiftRequest> request = ImageSiftRequest(options.detection);
  if (!sift || !request || !sift->request().Covers(*request)) return prepared;
  const std::size_t n = capture.frames.size();
  THROW_CHECK(images.size() == n && sift->size() == n);
  prepared.detections.resize(n);
  for (std::size_t f = 0; f < n && !stop.load(std::memory_order_relaxed); ++f) {
    if (const SiftFeatures* features = sift->IfMade(f)) {
      prepared.detections[f] = prepared.detector->Detect(f, images[f], capture.frames[f].camera, features);
    }
  }
  return prepared;
}

ObjectPosesResult EstimateObjectPoses(const Capture& capture, const std::vector<ObjectModel>& models,
                                      const std::vector<cv::Mat>& images, const std::vector<Rigid3d>& world_from_camera,
                                      const std::vector<bool>& use_frame, const ObjectPosesOptions& options,
                                      const ShapeEvidence& evidence, const ProgressCallback& progress, const SharedSift* sift,
                                      const cv::Mat& camera_mask, PreparedKeypoints prepared) {
  THROW_CHECK_OPTIONS(options);
  const std::size_t n = capture.frames.size();
  THROW_CHECK(images.size() == n && world_from_camera.size() == n && (sift == nullptr || sift->size() == n));
  THROW_CHECK(use_frame.empty() || use_frame.size() == n);
  ObjectPosesResult result;
  result.detections.resize(n);
  // Where a table is known, only what stands on it.
  const auto on_the_table = [&](std::vector<FusedObject> objects) {
    if (!evidence.Usable()) return objects;
    const TablePlane table = TableOfPlane(evidence.table_plane, *evidence.cloud, options.shape.min_height_m, world_from_camera);
    return OnTheTable(objects, models, table, options.table_margin_m, &result.off_table);
  };
  if (!options.UsesKeypoints()) {
    result.shape = DetectObjectsByShape(evidence, models, options.shape);
    result.objects = on_the_table(CombineObjects({}, result.shape.objects, models, options.shape.max_overlap));
    return result;
  }
  Timer timer;
  std::unique_ptr<KeypointDetector> detector = std::move(prepared.detector);
  if (!detector) {
    detector = options.detection.Make(capture, models);
    result.setup_s = timer.ElapsedSeconds();
  }
  result.detector = detector->Name();
  timer.Restart();
  const bool wants_sift = ImageSiftRequest(options.detection).has_value();
  THROW_CHECK(prepared.detections.empty() || prepared.detections.size() == n);
  std::size_t done = 0;
  std::mutex progress_mutex;
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t f) {
    if (use_frame.empty() || use_frame[f]) {
      std::vector<CuboidDetection> found;
      if (!prepared.detections.empty() && prepared.detections[f]) {
        found = std::move(*prepared.detections[f]);
      } else {
        // A pass is only made for a detector that uses it.
        const SiftFeatures* features = sift && wants_sift ? &sift->Frame(f) : nullptr;
        found = detector->Detect(f, images[f], capture.frames[f].camera, features);
      }
      result.detections[f] = WithoutMaskedDetections(std::move(found), camera_mask);
    }
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (progress) progress("detection", done, n);
  });
  result.detection_s = timer.ElapsedSeconds();
  for (std::size_t f = 0; f < prepared.detections.size(); ++f) {
    result.frames_beforehand += prepared.detections[f] && (use_frame.empty() || use_frame[f]);
  }
  std::vector<DetectionView> views(n);
  for (std::size_t f = 0; f < n; ++f) views[f] = {capture.frames[f].camera, world_from_camera[f], result.detections[f]};
  result.fusion = FusePoses(views, models, options.fusion);
  result.fusion_s = result.fusion.time_s;
  // The shape detector searches what the fused objects leave.
  if (!options.UsesShape()) {
    result.objects = on_the_table(result.fusion.objects);
    return result;
  }
  result.shape = DetectObjectsByShape(evidence, models, options.shape, result.fusion.objects);
  result.objects = on_the_table(
      CombineObjects(result.shape.confirmed_known, result.shape.objects, models, options.shape.max_overlap));
  return result;
}

}  // namespace mvf
