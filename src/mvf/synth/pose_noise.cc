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

MVF_DEFINE_OPTIONS_JSON(PoseNoiseOptions, rotation_sigma_deg, translation_sigma_m, hand_eye_rotation_deg, hand_eye_translation_m)

bool PoseNoiseOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(rotation_sigma_deg >= 0 && rotation_sigma_deg < 20, "rotation_sigma_deg", rotation_sigma_deg, "must be in [0, 20)")
      .That(translation_sigma_m >= 0 && translation_sigma_m < 0.5, "translation_sigma_m", translation_sigma_m,
            "must be in [0, 0.5)")
      .That(hand_eye_rotation_deg >= 0 && hand_eye_rotation_deg < 20, "hand_eye_rotation_deg", hand_eye_rotation_deg,
            "must be in [0, 20)")
      .That(hand_eye_translation_m >= 0 && hand_eye_translation_m < 0.5, "hand_eye_translation_m", hand_eye_translation_m,
            "must be in [0, 0.5)");
}

NoisyPoses ApplyKinematicNoise(const std::vector<Rigid3d>& true_world_from_camera,
                               const PoseNoiseOptions& options, Rng& rng) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  NoisyPoses noisy;
  noisy.true_camera_from_kinematic_camera = Rigid3d::FromRotationVector(
      options.hand_eye_rotation_deg * kDegToRad * RandomUnitVector(rng),
      options.hand_eye_translation_m * RandomUnitVector(rng));
  for (const Rigid3d& pose : true_world_from_camera) {
    const Rigid3d noise = Rigid3d::FromRotationVector(rng.NormalVector3(options.rotation_sigma_deg * kDegToRad),
                                                      rng.NormalVector3(options.translation_sigma_m));
    noisy.kinematic_world_from_camera.push_back(pose * noisy.true_camera_from_kinematic_camera * noise);
  }
  return noisy;
}

}  // namespace mvf
