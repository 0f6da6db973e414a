#include "mvf/synth/pose_noise.h"

#include <cmath>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

Eigen::Vector3d RandomUnitVector(Rng& rng) {
  Eigen::Vector3d v = rng.NormalVector3(1.0);
  while (v.norm() < 1e-6) v = rng.NormalVector3(1.0);
  return v.normalized();
}
}  // namespace

MVF_DEFINE_OPTIONS_JSON(PoseNoiseOptions, rotation_sigma_deg, translation_sigma_m, hand_eye_rotation_deg, hand_eye_translation_m, smooth_frames)

bool PoseNoiseOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(rotation_sigma_deg >= 0 && rotation_sigma_deg < 20, "rotation_sigma_deg", rotation_sigma_deg, "must be in [0, 20)")
      .That(translation_sigma_m >= 0 && translation_sigma_m < 0.5, "translation_sigma_m", translation_sigma_m,
            "must be in [0, 0.5)")
      .That(hand_eye_rotation_deg >= 0 && hand_eye_rotation_deg < 20, "hand_eye_rotation_deg", hand_eye_rotation_deg,
            "must be in [0, 20)")
      .That(hand_eye_translation_m >= 0 && hand_eye_translation_m < 0.5, "hand_eye_translation_m", hand_eye_translation_m,
            "must be in [0, 0.5)")
      .AtLeast("smooth_frames", smooth_frames, 0.0);
}

NoisyPoses ApplyKinematicNoise(const std::vector<Rigid3d>& true_world_from_camera,
                               const PoseNoiseOptions& options, Rng& rng) {
  THROW_CHECK_OPTIONS(options);
  NoisyPoses noisy;
  noisy.true_camera_from_kinematic_camera = Rigid3d::FromRotationVector(
      options.hand_eye_rotation_deg * kDegToRad * RandomUnitVector(rng),
      options.hand_eye_translation_m * RandomUnitVector(rng));
  const double carried = options.smooth_frames > 0 ? std::exp(-1 / options.smooth_frames) : 0;
  const double fresh = std::sqrt(1 - carried * carried);
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero(), translation = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < true_world_from_camera.size(); ++i) {
    // Translation first: the order GCC evaluated the two draws in when they were the arguments of
    // one call, so that the scenes of docs/benchmarks.md stay the same.
    const Eigen::Vector3d new_translation = rng.NormalVector3(options.translation_sigma_m);
    const Eigen::Vector3d new_rotation = rng.NormalVector3(options.rotation_sigma_deg * kDegToRad);
    // The first frame's error has the full sigma; each later one carries part of its predecessor's.
    rotation = i == 0 ? new_rotation : Eigen::Vector3d(carried * rotation + fresh * new_rotation);
    translation = i == 0 ? new_translation : Eigen::Vector3d(carried * translation + fresh * new_translation);
    const Rigid3d noise = Rigid3d::FromRotationVector(rotation, translation);
    noisy.kinematic_world_from_camera.push_back(true_world_from_camera[i] * noisy.true_camera_from_kinematic_camera * noise);
  }
  return noisy;
}

}  // namespace mvf
