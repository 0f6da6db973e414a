// The information limit of pose refinement from kinematic priors: the poses obtained by placing
// the TRUE relative geometry (true poses up to a world similarity) with the kinematic priors
// alone, also estimating the shared hand-eye offset. Their absolute error is what is left when
// the images are used perfectly; no method beats it on average.
#pragma once

#include <vector>

#include "mvf/geometry/rigid3d.h"

namespace mvf {

struct InformationLimitOptions {
  double rotation_sigma_deg = 0.3;     // weight of the rotation part of each prior, per axis
  double translation_sigma_m = 0.003;  // weight of the translation part, per axis
  bool estimate_hand_eye = true;       // false: the limit without the shared offset
};

// With S, H = argmin over a similarity S and a hand-eye offset H of
// sum_i |log((S T_i H)^-1 K_i)|^2 (weighted), returns the placed poses S T_i per frame.
// T_i: true world_from_camera; K_i: kinematic. `kinematic_camera_from_camera`, when not null,
// gets H^-1: the hand-eye offset as a refinement reports it (bundle_adjustment.h), which is what
// the images and priors determine of it at best.
std::vector<Rigid3d> InformationLimitPoses(const std::vector<Rigid3d>& true_world_from_camera,
                                           const std::vector<Rigid3d>& kinematic_world_from_camera,
                                           const InformationLimitOptions& options,
                                           Rigid3d* kinematic_camera_from_camera = nullptr);

}  // namespace mvf
