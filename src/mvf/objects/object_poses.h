// The whole of Level 3: per-view cuboid-keypoint detections of the known objects (the chosen
// detector, frames in parallel) fused across views into world poses (objects/pose_fusion.h).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/io/capture.h"
#include "mvf/objects/detectors.h"
#include "mvf/objects/object_model.h"
#include "mvf/objects/pose_fusion.h"
#include "mvf/util/options.h"
#include "mvf/util/progress.h"

namespace mvf {

struct ObjectPosesOptions {
  BackendChoice detection{KeypointDetectors(), "textured"};  // the per-view detector (detectors.h)
  PoseFusionOptions fusion;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ObjectPosesOptions);

struct ObjectPosesResult {
  std::vector<std::vector<CuboidDetection>> detections;  // per frame
  PoseFusionResult fusion;
  std::string detector;      // the detector's name
  double setup_s = 0;        // making the detector (templates, network weights)
  double detection_s = 0;    // every frame
  double fusion_s = 0;
  std::string BriefReport() const;
};

// `images` (BGR, per frame) seen from `world_from_camera` (the refined poses where Level 1 ran,
// else the kinematic ones); only the frames with `use_frame` true are detected in (all when
// empty: Level 1 leaves out the frames it could not register). `sift`, when given, holds the images' SIFT passes that Level 1 made
// (see ImageSiftRequest). Throws std::runtime_error for a detector that cannot be made (see
// KeypointDetectors).
ObjectPosesResult EstimateObjectPoses(const Capture& capture, const std::vector<ObjectModel>& models,
                                      const std::vector<cv::Mat>& images, const std::vector<Rigid3d>& world_from_camera,
                                      const std::vector<bool>& use_frame, const ObjectPosesOptions& options, const ProgressCallback& progress = {},
                                      const SharedSift* sift = nullptr);

}  // namespace mvf
