#include "mvf/synth/detection_simulator.h"

#include <utility>

#include "mvf/util/check.h"
#include "mvf/util/options.h"

namespace mvf {

bool DetectionNoiseOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("pixel_sigma", pixel_sigma, 0.0, 100.0)
      .InClosedOpen("missing_rate", missing_rate, 0.0, 1.0)
      .InRange("swap_rate", swap_rate, 0.0, 1.0)
      .InRange("outlier_rate", outlier_rate, 0.0, 1.0)
      .AtLeast("outlier_offset_m", outlier_offset_m, 0)
      .InRange("missed_view_rate", missed_view_rate, 0.0, 1.0)
      .AtLeast("min_visible_pixels", min_visible_pixels, 0)
      .InOpenClosed("min_confidence", min_confidence, 0.0, 1.0);
}

std::vector<CuboidDetection> SimulateDetections(const Camera& camera, const std::vector<TrueObjectInView>& objects,
                                                const DetectionNoiseOptions& options, Rng& rng) {
  THROW_CHECK_OPTIONS(options);
  std::vector<CuboidDetection> detections;
  for (const TrueObjectInView& object : objects) {
    if (object.visible_pixels < options.min_visible_pixels || rng.Bernoulli(options.missed_view_rate)) continue;
    Rigid3d camera_from_object = object.camera_from_object;
    if (rng.Bernoulli(options.outlier_rate)) {
      Eigen::Quaterniond random(rng.Normal(0, 1), rng.Normal(0, 1), rng.Normal(0, 1), rng.Normal(0, 1));
      camera_from_object = Rigid3d(random.normalized(), camera_from_object.translation +
                                                             rng.NormalVector3(options.outlier_offset_m));
    }
    CuboidDetection detection;
    detection.object = object.name;
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      const Eigen::Vector3d p = camera_from_object * object.keypoints_in_object[k];
      if (p.z() <= 1e-6 || rng.Bernoulli(options.missing_rate)) continue;
      const Eigen::Vector2d pixel =
          camera.Project(p) + Eigen::Vector2d(rng.Normal(0, options.pixel_sigma), rng.Normal(0, options.pixel_sigma));
      if (!camera.InImage(pixel)) continue;
      detection.keypoints_px[k] = pixel;
      detection.confidence[k] = rng.Uniform(options.min_confidence, 1.0);
    }
    if (rng.Bernoulli(options.swap_rate)) {
      const int a = rng.UniformInt(0, kNumCuboidKeypoints - 1);
      const int b = (a + rng.UniformInt(1, kNumCuboidKeypoints - 1)) % kNumCuboidKeypoints;
      std::swap(detection.keypoints_px[a], detection.keypoints_px[b]);
      std::swap(detection.confidence[a], detection.confidence[b]);
    }
    if (detection.NumPresent() >= 4) detections.push_back(detection);
  }
  return detections;
}

}  // namespace mvf
