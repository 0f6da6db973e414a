// What real rigs put in a wrist camera's view, rigid to the camera: the gripper's two fingers (with
// an optional cable), a backdrop that turns with the camera over part of the path, a clock burnt
// into the image. Drawn into each rendered frame in image space, which is exact for things rigid
// to the camera (they sit at the same pixels in every frame); the frames' true depth and labels
// get no depth and no instance there, and truth/rig_mask.png marks the pixels of the fingers and
// the cable.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

struct RigOverlayOptions {
  // Two fingers of a parallel gripper in the lower corners, about a tenth of the image: rubber
  // pads with ribs, screws, a printed logo.
  bool gripper = false;
  bool cable = false;  // a cable from the bottom edge up the right side (needs gripper)
  // The share of the frames, a run in the middle of the path, whose background (what is not the
  // table or an object on it) is a cloth backdrop fixed to the camera. [0, 1]
  double backdrop_share = 0;
  bool timestamp = false;  // a date and time with milliseconds in the top-left corner, per frame
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(RigOverlayOptions);

// The overlay of one capture: the same fingers, cable and backdrop in every frame.
class RigOverlay {
 public:
  // For images of `size`; draws its textures from `rng`.
  RigOverlay(const RigOverlayOptions& options, const cv::Size& size, int num_frames, Rng& rng);

  // Draws into `color` (CV_32FC3 in [0, 1], BGR) what frame `frame` sees; `background` (CV_8U,
  // non-zero where the room and not the table or its objects is seen) is where the backdrop goes.
  // Where the fingers or the cable are, `depth` (CV_32F) becomes 0 and `instance` (CV_16U) 0.
  void Apply(int frame, const cv::Mat& background, cv::Mat* color, cv::Mat* depth, cv::Mat* instance) const;

  // CV_8U, 255 where the fingers and the cable are (empty without them).
  const cv::Mat& RigMask() const { return rig_mask_; }
  bool Any() const;

 private:
  RigOverlayOptions options_;
  int num_frames_;
  cv::Mat rig_color_;  // CV_32FC3: the fingers and the cable
  cv::Mat rig_mask_;
  cv::Mat backdrop_;   // CV_32FC3, the whole image
};

}  // namespace mvf
