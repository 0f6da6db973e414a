#include "mvf/recon/view_selection.h"

#include <algorithm>
#include <cmath>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(KeyframeOptions, min_baseline_m, min_rotation_deg, max_keyframes)

bool KeyframeOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .AtLeast("min_baseline_m", min_baseline_m, 0)
      .AtLeast("min_rotation_deg", min_rotation_deg, 0)
      .AtLeast("max_keyframes", max_keyframes, 2);
}

bool MovedFrom(const Rigid3d& a, const Rigid3d& b, double baseline_m, double rotation_deg) {
  const double axis_cos = (a.rotation * Eigen::Vector3d::UnitZ()).dot(b.rotation * Eigen::Vector3d::UnitZ());
  return (b.translation - a.translation).norm() >= baseline_m || axis_cos <= std::cos(rotation_deg * kDegToRad);
}

std::vector<int> SelectKeyframes(const std::vector<Rigid3d>& world_from_camera, const KeyframeOptions& options) {
  THROW_CHECK_OPTIONS(options);
  std::vector<int> keyframes;
  for (std::size_t i = 0; i < world_from_camera.size(); ++i) {
    if (!keyframes.empty() && !MovedFrom(world_from_camera[keyframes.back()], world_from_camera[i],
                                         options.min_baseline_m, options.min_rotation_deg)) {
      continue;
    }
    keyframes.push_back(static_cast<int>(i));
  }
  if (keyframes.size() == 1 && world_from_camera.size() > 1) keyframes.push_back(world_from_camera.size() - 1);
  if (static_cast<int>(keyframes.size()) > options.max_keyframes) {
    std::vector<int> thinned;
    const double step = static_cast<double>(keyframes.size() - 1) / (options.max_keyframes - 1);
    for (int k = 0; k < options.max_keyframes; ++k) thinned.push_back(keyframes[std::lround(k * step)]);
    keyframes = std::move(thinned);
  }
  return keyframes;
}

MVF_DEFINE_OPTIONS_JSON(SourceViewOptions, max_source_views, preferred_angle_deg, sigma_below_deg, sigma_above_deg, min_score)

bool SourceViewOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .AtLeast("max_source_views", max_source_views, 1)
      .InOpen("preferred_angle_deg", preferred_angle_deg, 0.0, 90.0)
      .Greater("sigma_below_deg", sigma_below_deg, 0)
      .Greater("sigma_above_deg", sigma_above_deg, 0)
      .AtLeast("min_score", min_score, 0);
}

std::vector<int> SelectSourceViews(int reference, const std::vector<int>& candidates,
                                   const std::vector<Rigid3d>& world_from_camera, const SparseVisibility& sparse,
                                   const SourceViewOptions& options) {
  THROW_CHECK_OPTIONS(options);
  std::vector<double> score(world_from_camera.size(), 0.0);
  std::vector<char> is_candidate(world_from_camera.size(), 0);
  for (int c : candidates) {
    if (c != reference) is_candidate[c] = 1;
  }
  const Eigen::Vector3d reference_centre = world_from_camera[reference].translation;
  for (std::size_t p = 0; p < sparse.points.size(); ++p) {
    const std::vector<int>& frames = sparse.frames[p];
    if (std::find(frames.begin(), frames.end(), reference) == frames.end()) continue;
    const Eigen::Vector3d point = sparse.points[p].cast<double>();
    const Eigen::Vector3d ray_reference = (reference_centre - point).normalized();
    for (int f : frames) {
      if (!is_candidate[f]) continue;
      const Eigen::Vector3d ray = (world_from_camera[f].translation - point).normalized();
      const double theta = std::acos(std::clamp(ray.dot(ray_reference), -1.0, 1.0)) * 180.0 / M_PI;
      const double sigma = theta <= options.preferred_angle_deg ? options.sigma_below_deg : options.sigma_above_deg;
      const double d = theta - options.preferred_angle_deg;
      score[f] += std::exp(-d * d / (2 * sigma * sigma));
    }
  }
  std::vector<int> ranked;
  for (std::size_t f = 0; f < score.size(); ++f) {
    if (is_candidate[f] && score[f] >= options.min_score && score[f] > 0) ranked.push_back(static_cast<int>(f));
  }
  std::sort(ranked.begin(), ranked.end(), [&](int a, int b) { return score[a] > score[b] || (score[a] == score[b] && a < b); });
  if (static_cast<int>(ranked.size()) > options.max_source_views) ranked.resize(options.max_source_views);
  return ranked;
}

std::vector<std::pair<double, double>> DepthRangesFromSparsePoints(const std::vector<Rigid3d>& world_from_camera,
                                                                   const SparseVisibility& sparse) {
  std::vector<std::vector<double>> depths(world_from_camera.size());
  std::vector<Rigid3d> camera_from_world;
  for (const Rigid3d& pose : world_from_camera) camera_from_world.push_back(pose.Inverse());
  for (std::size_t p = 0; p < sparse.points.size(); ++p) {
    for (int f : sparse.frames[p]) depths[f].push_back((camera_from_world[f] * sparse.points[p].cast<double>()).z());
  }
  std::vector<std::pair<double, double>> ranges;
  for (std::vector<double>& d : depths) {
    if (d.empty()) {
      ranges.emplace_back(0.0, 0.0);
      continue;
    }
    std::sort(d.begin(), d.end());
    const std::size_t near_count = std::max<std::size_t>(1, d.size() * 3 / 100);
    const std::size_t far_count = std::max<std::size_t>(1, d.size() / 10);
    double near = 0, far = 0;
    for (std::size_t k = 0; k < near_count; ++k) near += d[k];
    for (std::size_t k = 0; k < far_count; ++k) far += d[d.size() - 1 - k];
    ranges.emplace_back(near / near_count, far / far_count);
  }
  return ranges;
}

}  // namespace mvf
