// Multi-view fusion of per-view cuboid-keypoint detections into world poses of known objects
// (the paper's MV-DOPE), one class at a time:
//  1. per detection, PnP gives a candidate world_from_object (through the view's pose), with the
//     mean keypoint confidence w_avg and a PnP-subset consistency weight w_pnp (leave-one-out PnP,
//     spread of the reprojected keypoints);
//  2. candidates below `min_confidence` are dropped; the rest are grouped by position (and within
//     a group, fused one instance after another), so several instances of one class come out as
//     several objects; groups seen by fewer than `min_views` views are dropped (the distance
//     filter), and a fused pose needs as many supporting views and `min_view_share` of the views
//     that see its centre; of two poses whose cuboids overlap, the better supported stays;
//  3. per group, Gaussian rotation samples around each candidate with its position fixed; the
//     sample with the least weighted (robust) reprojection error over all views is T*;
//  4. X-means on the candidates' rotations (relative to R*, modulo the symmetry); each candidate's
//     resampling weight falls with the angle between its cluster's mean and R*;
//  5. a second, wider sampling around T* with the new weights gives a new T*;
//  6. Levenberg-Marquardt (Ceres) over all views and keypoints with a robust loss.
// Reprojection errors are taken against the detected keypoints (the paper compares with the
// reprojections of each candidate's own PnP pose, which the detected keypoints approximate).
// Symmetric objects take, per view, the symmetry rotation that fits that view best.
// Reference: Lin, Tremblay, Tyree, Vela, Birchfield, Multi-View Fusion for Multi-Level Robotic
// Scene Understanding, IROS 2021 (section III-C); Collet, Srinivasa, Efficient multi-view object
// recognition and full pose estimation, ICRA 2010.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/objects/object_model.h"
#include "mvf/optim/xmeans.h"
#include "mvf/util/options.h"

namespace mvf {

// The detections of one image, with the camera and its (refined) pose.
struct DetectionView {
  Camera camera;
  Rigid3d world_from_camera;
  std::vector<CuboidDetection> detections;  // any objects, any number of instances
};

struct PoseFusionOptions {
  int min_keypoints = 4;         // detections with fewer present keypoints are dropped, [4, 9]
  double min_confidence = 0.05;  // candidates with a lower w_avg are dropped, [0, 1]
  // w_pnp = exp(-s^2 / (2 sigma^2)) for the RMS spread s (pixels) of the keypoints reprojected
  // from the leave-one-out PnP poses; detections with only 4 keypoints get `pnp_weight_4`.
  double pnp_sigma_px = 5;     // > 0
  double pnp_weight_4 = 0.5;   // [0, 1]
  // Candidates closer than this share of the cuboid's longest edge (at least 2 cm) form a group,
  // [0.1, 5]; PnP depths scatter by centimetres, so instances close together share a group and
  // are fused one after the other from the candidates that the previous ones left unexplained.
  double instance_radius = 0.5;
  int max_instances_per_group = 4;  // [1, 20]
  // Of two fused poses of a class whose cuboids overlap by more than this share (of volume),
  // the one with fewer supporting views is dropped, [0, 1].
  double max_overlap = 0.2;
  int min_views = 3;  // views an instance needs (capped by the number of views), [1, 1000]
  // ... and at least this share of the views whose image its centre falls in, [0, 1].
  double min_view_share = 0.05;
  // First sampling (paper: 20 rotations, sigma 0.001, about each candidate's rotation).
  int rotation_samples = 20;       // [0, 1000]
  double rotation_sigma = 0.001;   // radians per axis, >= 0
  // Second sampling about T* (paper: 100 translations sigma 0.25 cm, 10 rotations sigma 0.01);
  // every translation is combined with every rotation.
  int second_translation_samples = 100;   // [0, 10000]
  double second_translation_sigma_m = 0.0025;
  int second_rotation_samples = 10;       // [0, 1000]
  double second_rotation_sigma = 0.01;    // radians per axis
  // w_resample = exp(-a^2 / (2 sigma^2)) for the angle a between a candidate's X-means cluster
  // mean and R* (not given in the paper), degrees, > 0.
  double resample_sigma_deg = 10;
  XMeansOptions xmeans;
  // Cauchy scale of the reprojection errors in the sampling and in Levenberg-Marquardt, pixels;
  // 0 = plain squared errors as in the paper (one wild detection then drags the pose).
  double robust_loss_px = 8;
  int max_lm_iterations = 50;  // [0, 1000]
  // A view supports the fused pose when its detection's RMS reprojection error is below this.
  double inlier_threshold_px = 10;  // > 0
  int symmetry_steps = 36;  // turns tried for cylindrical objects, [4, 360]
  std::uint64_t seed = 1;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PoseFusionOptions);

struct FusedObject {
  std::string name;
  Rigid3d world_from_object;
  // Mean over the instance's candidates of w_avg for those that support the pose, 0 for the
  // rest: in [0, 1], higher is better.
  double score = 0;
  int views = 0;       // views whose detection supports the pose
  int candidates = 0;  // candidates grouped into this instance
  double rms_reprojection_px = 0;  // over the supporting views' keypoints
  // Which detector found it: "keypoints" (this fusion) or "shape" (shape_detector.h, where
  // `views` counts the depth maps that confirm it and `score` is its verification score).
  std::string source = "keypoints";
};

struct PoseFusionResult {
  std::vector<FusedObject> objects;  // per class in the order of `models`, best score first
  int num_detections = 0;   // detections of the given classes
  int num_candidates = 0;   // with a PnP pose and enough confidence
  double time_s = 0;
  std::string BriefReport() const;
};

// Fuses the detections of `views` for every class of `models` (detections of other names are
// ignored). Deterministic for a seed. Throws std::invalid_argument for invalid options.
PoseFusionResult FusePoses(const std::vector<DetectionView>& views, const std::vector<ObjectModel>& models,
                           const PoseFusionOptions& options);

}  // namespace mvf
