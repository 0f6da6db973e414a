#include "mvf/objects/dope_decoding.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(DopeDecodingOptions, smoothing_sigma, peak_threshold, object_threshold, corner_threshold, refinement, window, max_affinity_difference, min_keypoints, output_stride, upsampling_offset)

bool DopeDecodingOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .AtLeast("smoothing_sigma", smoothing_sigma, 0)
      .InRange("peak_threshold", peak_threshold, 0.0, 1.0)
      .InRange("object_threshold", object_threshold, 0.0, 1.0)
      .InRange("corner_threshold", corner_threshold, 0.0, 1.0)
      .That(window >= 1 && window % 2 == 1, "window", window, "must be odd and >= 1")
      .InRange("max_affinity_difference", max_affinity_difference, 0.0, 2.0)
      .InRange("min_keypoints", min_keypoints, 1, kNumCuboidKeypoints)
      .AtLeast("output_stride", output_stride, 1);
}

namespace {

struct Peak {
  Eigen::Vector2d map;  // refined, map pixels (x = column)
  int x = 0, y = 0;     // the peak's map pixel
  double raw = 0;       // raw belief at the peak
  double smoothed = 0;
};

// Offset in (-0.5, 0.5) of the vertex of the parabola through the logs of three samples.
double LogParabolaOffset(double left, double centre, double right) {
  constexpr double kFloor = 1e-12;
  const double l = std::log(std::max(left, kFloor)), c = std::log(std::max(centre, kFloor)),
               r = std::log(std::max(right, kFloor));
  const double curvature = l - 2 * c + r;
  if (curvature >= 0) return 0;  // flat or not a maximum
  return std::clamp(0.5 * (l - r) / curvature, -0.5, 0.5);
}

// Local maxima of the smoothed map (>= their 4 neighbours, above the threshold), refined as the
// options say.
std::vector<Peak> FindPeaks(const cv::Mat& raw, const DopeDecodingOptions& options) {
  cv::Mat smoothed;
  if (options.smoothing_sigma > 0) {
    cv::GaussianBlur(raw, smoothed, cv::Size(0, 0), options.smoothing_sigma, options.smoothing_sigma, cv::BORDER_CONSTANT);
  } else {
    smoothed = raw;
  }
  std::vector<Peak> peaks;
  const int half = options.window / 2;
  for (int y = 0; y < raw.rows; ++y) {
    for (int x = 0; x < raw.cols; ++x) {
      const float v = smoothed.at<float>(y, x);
      if (!(v > options.peak_threshold)) continue;
      if ((x > 0 && smoothed.at<float>(y, x - 1) > v) || (x + 1 < raw.cols && smoothed.at<float>(y, x + 1) > v) ||
          (y > 0 && smoothed.at<float>(y - 1, x) > v) || (y + 1 < raw.rows && smoothed.at<float>(y + 1, x) > v)) {
        continue;
      }
      Peak peak;
      peak.x = x;
      peak.y = y;
      peak.raw = raw.at<float>(y, x);
      peak.smoothed = v;
      if (options.refinement == DopeDecodingOptions::Refinement::kGaussian) {
        const auto at = [&](int xx, int yy) {
          return xx < 0 || yy < 0 || xx >= raw.cols || yy >= raw.rows ? 0.0 : smoothed.at<float>(yy, xx);
        };
        peak.map = Eigen::Vector2d(x + LogParabolaOffset(at(x - 1, y), v, at(x + 1, y)),
                                   y + LogParabolaOffset(at(x, y - 1), v, at(x, y + 1)));
        peaks.push_back(peak);
        continue;
      }
      double sum = 0;
      Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
      for (int dy = -half; dy <= half; ++dy) {
        for (int dx = -half; dx <= half; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= raw.cols || yy >= raw.rows) continue;
          const double w = std::max(0.0f, raw.at<float>(yy, xx));
          sum += w;
          weighted += w * Eigen::Vector2d(xx, yy);
        }
      }
      peak.map = sum > 0 ? Eigen::Vector2d(weighted / sum) : Eigen::Vector2d(x, y);
      peaks.push_back(peak);
    }
  }
  return peaks;
}

}  // namespace

std::vector<CuboidDetection> DecodeDope(const std::vector<cv::Mat>& belief, const std::vector<cv::Mat>& affinity,
                                        const DopeDecodingOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(belief.size() == kNumCuboidKeypoints && affinity.size() == 2 * (kNumCuboidKeypoints - 1));
  for (const cv::Mat& m : belief) THROW_CHECK(m.type() == CV_32F && m.size() == belief[0].size());
  for (const cv::Mat& m : affinity) THROW_CHECK(m.type() == CV_32F && m.size() == belief[0].size());
  const auto to_image = [&](const Eigen::Vector2d& map) {
    return Eigen::Vector2d((map.array() + options.upsampling_offset) * options.output_stride);
  };
  // Objects start at centroid peaks.
  struct Object {
    Eigen::Vector2d centroid_map;
    CuboidDetection detection;
    std::array<double, kNumCuboidKeypoints - 1> corner_belief{};
  };
  std::vector<Object> objects;
  for (const Peak& peak : FindPeaks(belief[8], options)) {
    if (peak.raw <= options.object_threshold) continue;
    Object object;
    object.centroid_map = peak.map;
    object.detection.keypoints_px[8] = to_image(peak.map);
    object.detection.confidence[8] = std::clamp(peak.raw, 1e-6, 1.0);
    objects.push_back(object);
  }
  // Corners join the nearest object whose direction agrees with the corner's affinity.
  for (int corner = 0; corner < kNumCuboidKeypoints - 1; ++corner) {
    for (const Peak& peak : FindPeaks(belief[corner], options)) {
      if (peak.raw <= options.corner_threshold) continue;
      Eigen::Vector2d field(affinity[2 * corner].at<float>(peak.y, peak.x), affinity[2 * corner + 1].at<float>(peak.y, peak.x));
      if (field.norm() < 1e-9) continue;
      field.normalize();
      int best = -1;
      double best_distance = std::numeric_limits<double>::infinity();
      for (std::size_t o = 0; o < objects.size(); ++o) {
        const Eigen::Vector2d to_centroid = objects[o].centroid_map - peak.map;
        const double distance = to_centroid.norm();
        if (distance < 1e-9) continue;
        if ((field - to_centroid / distance).norm() >= options.max_affinity_difference) continue;
        if (distance < best_distance) {
          best_distance = distance;
          best = static_cast<int>(o);
        }
      }
      if (best < 0 || peak.raw <= objects[best].corner_belief[corner]) continue;  // the stronger corner wins
      objects[best].corner_belief[corner] = peak.raw;
      objects[best].detection.keypoints_px[corner] = to_image(peak.map);
      objects[best].detection.confidence[corner] = std::clamp(peak.raw, 1e-6, 1.0);
    }
  }
  std::vector<CuboidDetection> detections;
  for (const Object& object : objects) {
    if (object.detection.NumPresent() >= options.min_keypoints) detections.push_back(object.detection);
  }
  return detections;
}

}  // namespace mvf
