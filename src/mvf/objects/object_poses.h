// The whole of Level 3: per-view cuboid-keypoint detections of the known objects (the chosen
// keypoint detector, frames in parallel) fused across views into world poses
// (objects/pose_fusion.h), and the known objects found by their shape in Level 1's cloud and
// depth maps (objects/shape_detector.h); by default both, combined into one set of objects.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/io/capture.h"
#include "mvf/objects/detectors.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/pose_fusion.h"
#include "mvf/objects/shape_detector.h"
#include "mvf/optim/table_plane.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct ObjectPosesOptions {
  // "combined" (the fused keypoint detections and the shape detector's objects, one set: a shape
  // object whose solid overlaps a fused one's by more than shape.max_overlap is the same object),
  // "keypoints" (the keypoint detector and the fusion alone) or "shape" (the shape detector alone).
  std::string detector = "combined";
  KeypointDetectorRegistry::Choice detection{KeypointDetectors(), "textured"};  // the per-view keypoint detector (detectors.h)
  PoseFusionOptions fusion;
  ShapeDetectorOptions shape;
  // A found object stands on the table: one whose centre (its cuboid's) lies under the table
  // plane, or whose foot on the plane lies beyond the table's visible top (the convex hull of the
  // cloud's points within shape.min_height_m of the plane) grown by this margin, is not reported
  // (a likeness on a wall, the floor, a shelf past the table's edge) but named in the result.
  // Where no table is known (no Level 1 cloud), every object is kept. >= 0
  double table_margin_m = 0.05;
  bool UsesKeypoints() const { return detector != "shape"; }
  bool UsesShape() const { return detector != "keypoints"; }
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ObjectPosesOptions);

struct ObjectPosesResult {
  std::vector<FusedObject> objects;  // what Level 3 found (the fused ones, then the shape detector's)
  std::vector<std::vector<CuboidDetection>> detections;  // per frame
  PoseFusionResult fusion;
  ShapeDetectionResult shape;
  // Objects found off the table (ObjectPosesOptions::table_margin_m), not in `objects`.
  std::vector<FusedObject> off_table;
  std::string detector;      // the keypoint detector's name (empty when it did not run)
  // Making the detector (templates, network weights); where it was made beforehand, the caller's
  // wait for it.
  double setup_s = 0;
  double detection_s = 0;    // every frame not detected in beforehand
  int frames_beforehand = 0;  // frames whose detections were made beforehand (PreparedKeypoints)
  double fusion_s = 0;
  std::string BriefReport() const;
};

// `fused` (the keypoint fusion's objects that the depth maps confirm), then each of `by_shape`
// whose DOPE cuboid overlaps none of those (nor an earlier one) by more than `max_overlap` of its
// volume, marked "shape".
std::vector<FusedObject> CombineObjects(const std::vector<FusedObject>& fused, const std::vector<FusedObject>& by_shape,
                                        const std::vector<ObjectModel>& models, double max_overlap);

// `objects` split into those that stand on `table` (their cuboid's centre above its plane, its
// foot within its hull grown by `margin`) and the others, in `off_table`.
std::vector<FusedObject> OnTheTable(const std::vector<FusedObject>& objects, const std::vector<ObjectModel>& models,
                                    const TablePlane& table, double margin, std::vector<FusedObject>* off_table);

// `detections` without those most of whose keypoints inside the image fall where `camera_mask`
// (CV_8U at the image size, 0 = not the scene: what Level 1 found rigid to the camera, or the
// capture's camera.mask; empty: none) is 0: a known object's likeness on the gripper or on a
// backdrop that turns with the camera. An object the gripper hides in part keeps its detection.
std::vector<CuboidDetection> WithoutMaskedDetections(std::vector<CuboidDetection> detections, const cv::Mat& camera_mask);

// options.detection's detector made before Level 3 runs, with the detections it made then.
struct PreparedKeypoints {
  std::unique_ptr<KeypointDetector> detector;
  // Per frame, its detections (before WithoutMaskedDetections) where they were made.
  std::vector<std::optional<std::vector<CuboidDetection>>> detections;
};

// Makes options.detection's detector and, for a detector on SIFT features that `sift` covers,
// detects in each frame whose pass `sift` already holds (SharedSift::IfMade: it never makes one,
// so it holds up none of the stages that do), in frame order, until `stop` is set. Throws as
// EstimateObjectPoses does for a detector that cannot be made.
PreparedKeypoints PrepareKeypoints(const Capture& capture, const std::vector<ObjectModel>& models,
                                   const std::vector<cv::Mat>& images, const ObjectPosesOptions& options,
                                   const SharedSift* sift, const std::atomic<bool>& stop);

// `images` (BGR, per frame) seen from `world_from_camera` (the refined poses where Level 1 ran,
// else the kinematic ones); only the frames with `use_frame` true are detected in (all when
// empty: Level 1 leaves out the frames it could not register). `sift`, when given, holds the
// images' SIFT passes that Level 1 made (see ImageSiftRequest). Detections on `camera_mask`'s
// black pixels are dropped (WithoutMaskedDetections). `evidence` is what the shape
// detector reads (Level 1's cloud and depth maps, the table); without it (not Usable()) the
// shape detector finds nothing. `prepared`, when it holds a detector, is PrepareKeypoints's for
// the same inputs (a run makes it while the levels below run: scene/pipeline.cc); otherwise the
// detector is made here. Throws std::runtime_error for a detector that cannot be made (see
// KeypointDetectors).
ObjectPosesResult EstimateObjectPoses(const Capture& capture, const std::vector<ObjectModel>& models,
                                      const std::vector<cv::Mat>& images, const std::vector<Rigid3d>& world_from_camera,
                                      const std::vector<bool>& use_frame, const ObjectPosesOptions& options,
                                      const ShapeEvidence& evidence, const ProgressCallback& progress = {},
                                      const SharedSift* sift = nullptr, const cv::Mat& camera_mask = cv::Mat(),
                                      PreparedKeypoints prepared = {});

}  // namespace mvf
