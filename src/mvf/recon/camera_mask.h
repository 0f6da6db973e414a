// What moves with the camera: the image regions rigid to it (a gripper's fingers, a cable, a
// backdrop that turns with a turntable or a gantry, a clock burnt into the image) found from the
// features, as a per-capture self-mask. Such regions hold features that stay at the same pixels,
// with the same descriptor, while the arm moves the camera far enough that a point of the scene
// would have moved; their matches make the adjustment bend the poses towards a camera that did
// not move (a wrist camera's gripper, a ring's backdrop), so they are taken out before matching.
// The project's own method: no library finds them.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/recon/features.h"
#include "mvf/recon/matching.h"
#include "mvf/util/options.h"

namespace mvf {

struct CameraMaskOptions {
  bool enabled = true;  // false: no region is found rigid to the camera
  // A feature of frame a and one of frame b at most this far apart (pixels at 640x480,
  // ImageScale) with descriptors this similar (cosine of SIFT descriptors) stayed in place. (0, 20]
  // and (0, 1]
  double max_flow_px = 2.0;
  double min_descriptor_cosine = 0.95;
  // ... where a point of the scene would have moved at least this far (pixels at 640x480) at every
  // depth from half to twice the pair's depth and at infinity, by the kinematic poses. > 0
  double min_scene_flow_px = 12.0;
  // Cells of this size (pixels at 640x480) where at least min_pairs pairs, and at least
  // min_pair_share of the pairs where the cell could tell, saw features stay in place are rigid
  // to the camera; the mask is those cells grown by one. On the generated 60-frame scenes (270
  // pairs) a cell of the scene has at most 3 such pairs (1%), a gripper's about 200, a backdrop
  // on a third of the frames 30-46 (12-18%). cell_px in [4, 64], min_pairs >= 1,
  // min_pair_share in [0, 1].
  double cell_px = 16.0;
  int min_pairs = 8;
  double min_pair_share = 0.05;
  // The cells' mask is then cut to the pixels of the rig: within the found cells, a pixel whose
  // grey level (smoothed over 5 x 5) varies over the frames of constancy_frames whose cells
  // there are rigid by more than trim_max_range grey levels plus trim_relative_range of its
  // mean is the scene moving behind the rig; what is left, closed and grown by trim_margin_px
  // (pixels at 640x480: a feature on the rim sees both), is masked. On the generated gripper
  // (9.4% of the image, seeds 1-5) the cells alone masked 15.8%, cut 11.3%.
  // trim_max_range >= 0, trim_relative_range in [0, 1], trim_margin_px in [0, 32].
  bool trim_to_pixels = true;
  double trim_max_range = 8.0;
  double trim_relative_range = 0.2;
  double trim_margin_px = 8.0;
  // What holds no feature of the rig (its plain parts) is found by its colour: pixels whose grey
  // level (at a quarter of the resolution) varies by at most this much over up to
  // constancy_frames frames spread over the capture, joined to what the features found, are in
  // every frame's mask. Plain parts of the scene so joined hold no feature and get no depth
  // either. >= 0 grey levels of 255 (0: off), >= 2.
  double max_constant_range = 6.0;
  int constancy_frames = 24;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(CameraMaskOptions);

// Where each frame sees the scene. A capture-wide mask (what is rigid to the camera in any frame,
// and the capture's camera.mask) and, per frame, the part of it that frame sees: a backdrop that
// turns with the camera over part of the path is masked in those frames only.
struct CameraMasks {
  cv::Mat capture;  // CV_8U at the image size: 255 = scene, 0 = rigid to the camera or masked
  // Masked in every frame: the capture's camera.mask and what is rigid to the camera throughout,
  // in the same convention; empty: none.
  cv::Mat given;
  // Per frame, CV_8U cells of cell_px pixels: 255 where that frame sees something rigid to the
  // camera; empty when nothing was found.
  std::vector<cv::Mat> frame_cells;
  double cell_px = 0;
  // CV_8U at the image size: 255 where, within the cells, the pixels are the rig's
  // (TrimToConstantPixels); empty: the cells whole.
  cv::Mat rig_pixels;

  // True when every pixel of every frame is the scene.
  bool Empty() const { return capture.empty(); }
  // The share of the image that the capture-wide mask takes (0 when Empty()).
  double MaskedShare() const;
  // Frame `frame`'s mask at the image size (255 = scene); empty when Empty().
  cv::Mat Frame(int frame) const;
};

struct CameraMaskResult {
  CameraMasks masks;         // without the capture's own mask
  int rigid_cells = 0, cells = 0;
  int pairs_used = 0;        // pairs whose motion could tell somewhere
  int static_matches = 0;    // feature pairs that stayed in place where the scene would have moved
};

// From the features of frames with one camera (`camera`) and their kinematic poses, over the
// image pairs `pairs` (which should include neighbours in capture order). Deterministic.
CameraMaskResult FindRigidToCamera(const std::vector<FrameFeatures>& features, const Camera& camera,
                                   const std::vector<Rigid3d>& kinematic_world_from_camera,
                                   const std::vector<ImagePair>& pairs, const CameraMaskOptions& options);

// Cuts `masks` (found by FindRigidToCamera for `camera`) from its cells to the pixels of the rig:
// those of constant colour over the frames (`images`, CV_8UC3, the capture's) where their cell is
// rigid, with trim_margin_px around them (CameraMaskOptions). No change when nothing was found.
void TrimToConstantPixels(const std::vector<cv::Mat>& images, const Camera& camera, const CameraMaskOptions& options,
                          CameraMasks* masks);

// Adds to `masks` (found by FindRigidToCamera) the pixels of constant colour joined to what it
// found: the plain parts of a rig (`images`, CV_8UC3, the capture's frames). No change when
// nothing was found.
void AddConstantPixels(const std::vector<cv::Mat>& images, const CameraMaskOptions& options, CameraMasks* masks);

// `matches` (index in a, index in b) of the pair without those that stayed in place (within
// max_flow_px) where a point of the scene would have moved (min_scene_flow_px): features on the
// rim of something rigid to the camera that the mask's cells leave out.
void DropStaticMatches(const FrameFeatures& a, const FrameFeatures& b, const Camera& camera, const Rigid3d& world_from_a,
                       const Rigid3d& world_from_b, double depth_m, const CameraMaskOptions& options,
                       std::vector<std::pair<int, int>>* matches);

// `features` without the keypoints where `mask` (CV_8U, 0 = not the scene) is 0.
FrameFeatures FeaturesInMask(const FrameFeatures& features, const cv::Mat& mask);

}  // namespace mvf
