// One of Level 1's fused depth maps, as every level reads it: the dense reconstruction makes
// them (recon/dense_reconstruction.h), Level 2's depth refinement and free-space test and Level 3's
// shape detector read them, OUT/depth/ holds them as 16-bit millimetre PNGs.
#pragma once

#include <opencv2/core.hpp>

namespace mvf {

struct FusedDepthMap {
  int frame = 0;  // the capture's frame
  cv::Mat depth;  // z-depth, CV_32F metres, 0 = none, on the frame's own (distorted) pixel grid
};

}  // namespace mvf
