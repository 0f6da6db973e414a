// The error of poses from a robot arm's forward kinematics: a constant hand-eye (flange to
// camera) calibration error shared by all frames, plus small independent noise per frame.
#pragma once

#include <string>
#include <vector>

#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

struct PoseNoiseOptions {
  double rotation_sigma_deg = 0.3;    // per-frame rotation noise, each axis N(0, sigma), >= 0
  double translation_sigma_m = 0.003;  // per-frame translation noise, each axis N(0, sigma), >= 0
  double hand_eye_rotation_deg = 0.5;  // constant error: angle about a random axis, >= 0
  double hand_eye_translation_m = 0.005;  // constant error: length in a random direction, >= 0
  // A real arm's error comes from its joints' offsets and changes smoothly along the path: each
  // frame keeps exp(-1 / smooth_frames) of its predecessor's error, fresh noise keeping sigma per
  // axis (an AR(1) process over about this many frames), so that neighbours' relative motions are
  // nearly exact. 0: independent per frame. >= 0
  double smooth_frames = 0;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(PoseNoiseOptions);

struct NoisyPoses {
  std::vector<Rigid3d> kinematic_world_from_camera;
  Rigid3d true_camera_from_kinematic_camera;  // the constant hand-eye error
};

// kinematic_i = true_i * hand_eye * noise_i, all in the camera frame.
NoisyPoses ApplyKinematicNoise(const std::vector<Rigid3d>& true_world_from_camera,
                               const PoseNoiseOptions& options, Rng& rng);

}  // namespace mvf
