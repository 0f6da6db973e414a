#include "mvf/recon/matching.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>

#include <opencv2/calib3d.hpp>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PairSelectionOptions, max_partners, max_view_angle_deg, min_baseline_m)

bool PairSelectionOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("max_partners", max_partners, 1, 50)
      .InOpenClosed("max_view_angle_deg", max_view_angle_deg, 0.0, 90.0)
      .AtLeast("min_baseline_m", min_baseline_m, 0);
}

MVF_DEFINE_OPTIONS_JSON(MatchingOptions, max_ratio, ransac_threshold_px, min_inliers)

bool MatchingOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("max_ratio", max_ratio, 0.0, 1.0)
      .InOpenClosed("ransac_threshold_px", ransac_threshold_px, 0.0, 10.0)
      .AtLeast("min_inliers", min_inliers, 8);
}

double ImageScale(const Camera& camera) { return std::hypot(camera.width, camera.height) / 800.0; }

std::vector<ImagePair> SelectImagePairs(const std::vector<Rigid3d>& world_from_camera, const std::vector<Camera>& cameras,
                                        const PairSelectionOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(world_from_camera.size() == cameras.size());
  const int n = static_cast<int>(world_from_camera.size());
  const double max_angle = options.max_view_angle_deg * M_PI / 180;
  std::vector<std::vector<std::pair<double, int>>> partners(n);
  std::map<std::pair<int, int>, double> depth_of;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d ci = world_from_camera[i].translation;
    const Eigen::Vector3d di = world_from_camera[i].rotation * Eigen::Vector3d::UnitZ();
    for (int j = i + 1; j < n; ++j) {
      const Eigen::Vector3d cj = world_from_camera[j].translation;
      const Eigen::Vector3d dj = world_from_camera[j].rotation * Eigen::Vector3d::UnitZ();
      const double angle = std::acos(std::clamp(di.dot(dj), -1.0, 1.0));
      if (angle > max_angle || (cj - ci).norm() < options.min_baseline_m) continue;
      // Closest points of the two optical axes: their midpoint is the common fixation point.
      const Eigen::Vector3d w = ci - cj;
      const double b = di.dot(dj), d = di.dot(w), e = dj.dot(w);
      const double denominator = 1 - b * b;
      const double si = denominator > 1e-9 ? (b * e - d) / denominator : 0.5;
      const double sj = denominator > 1e-9 ? (e - b * d) / denominator : 0.5;
      if (si <= 0 || sj <= 0) continue;
      const Eigen::Vector3d fixation = 0.5 * (ci + si * di + cj + sj * dj);
      bool seen = true;
      for (int k : {i, j}) {
        const Eigen::Vector3d p = world_from_camera[k].Inverse() * fixation;
        seen &= p.z() > 0 && cameras[k].InImage(cameras[k].Project(p));
      }
      if (!seen) continue;
      depth_of[{i, j}] = std::min(si, sj);
      partners[i].emplace_back(angle, j);
      partners[j].emplace_back(angle, i);
    }
  }
  std::set<std::pair<int, int>> kept;
  for (int i = 0; i < n; ++i) {
    std::sort(partners[i].begin(), partners[i].end());
    if (static_cast<int>(partners[i].size()) > options.max_partners) partners[i].resize(options.max_partners);
    for (const auto& [angle, j] : partners[i]) kept.emplace(std::min(i, j), std::max(i, j));
  }
  std::vector<ImagePair> pairs;
  for (const auto& [a, b] : kept) pairs.push_back({a, b, depth_of.at({a, b})});
  return pairs;
}

std::vector<std::pair<int, int>> MatchGuided(const FrameFeatures& a, const FrameFeatures& b,
                                             const Camera& camera_a, const Camera& camera_b,
                                             const Rigid3d& world_from_a, const Rigid3d& world_from_b, double band_px,
                                             const MatchingOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(band_px > 0);
  THROW_CHECK(a.descriptors.type() == CV_16S && a.descriptors.cols == 128 && b.descriptors.type() == CV_16S &&
              b.descriptors.cols == 128);
  THROW_CHECK(a.inverse_norms.size() == a.keypoints.size() && b.inverse_norms.size() == b.keypoints.size());
  if (a.keypoints.size() < 8 || b.keypoints.size() < 8) return {};
  // Undistorted normalised coordinates; the epipolar band is measured in b's pixels.
  auto normalise = [](const FrameFeatures& features, const Camera& camera) {
    std::vector<Eigen::Vector3d> rays;
    rays.reserve(features.keypoints.size());
    for (const Eigen::Vector2d& k : features.keypoints) rays.push_back(camera.PixelToRay(k));
    return rays;
  };
  const std::vector<Eigen::Vector3d> rays_a = normalise(a, camera_a), rays_b = normalise(b, camera_b);
  const Rigid3d b_from_a = world_from_b.Inverse() * world_from_a;
  const Eigen::Matrix3d essential = Skew(b_from_a.translation) * b_from_a.RotationMatrix();
  const double band = band_px / std::sqrt(camera_b.fx * camera_b.fy);
  const int na = static_cast<int>(rays_a.size()), nb = static_cast<int>(rays_b.size());
  const float max_ratio_squared = static_cast<float>(options.max_ratio * options.max_ratio);

  // All epipolar lines in b pass through the epipole, b_from_a.translation. Near the image they
  // run about along (t.x, t.y): b's keypoints are sorted by their coordinate v across that
  // direction, so that the band of a line, over b's extent u along it, is one range of v found
  // by binary search (widened by a rounding margin; the exact test below decides). With the
  // integer descriptors below: matching 5.95 -> 3.35 s of a 120-frame 1280x720 capture, 1.28 ->
  // 0.88 s of a 60-frame 640x480 one, the same matches but for rounding.
  Eigen::Vector2d along = b_from_a.translation.head<2>();
  along = along.norm() > 1e-12 ? along.normalized() : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d across(-along.y(), along.x());
  std::vector<int> order(nb);  // b's keypoints by v
  std::vector<double> v_of(nb);
  double u_min = std::numeric_limits<double>::max(), u_max = std::numeric_limits<double>::lowest();
  for (int j = 0; j < nb; ++j) {
    order[j] = j;
    v_of[j] = across.dot(rays_b[j].head<2>());
    const double u = along.dot(rays_b[j].head<2>());
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
  }
  std::sort(order.begin(), order.end(), [&](int x, int y) { return v_of[x] < v_of[y]; });
  // b in that order: coordinates (float, for the band test that the compiler vectorises),
  // descriptors and their inverse lengths.
  std::vector<double> v_sorted(nb);
  std::vector<float> xb(nb), yb(nb), offset(nb), inverse_norm_b(nb);
  cv::Mat descriptors_b(nb, 128, CV_16S);
  for (int k = 0; k < nb; ++k) {
    const int j = order[k];
    v_sorted[k] = v_of[j];
    xb[k] = static_cast<float>(rays_b[j].x());
    yb[k] = static_cast<float>(rays_b[j].y());
    inverse_norm_b[k] = b.inverse_norms[j];
    std::memcpy(descriptors_b.ptr<std::int16_t>(k), b.descriptors.ptr<std::int16_t>(j), 128 * sizeof(std::int16_t));
  }

  // For each keypoint of a: best and second-best descriptor distance among b's keypoints in the
  // band. Track the best a for every b for the mutual check.
  std::vector<int> best_of_a(na, -1);  // a position in `order`
  std::vector<float> best_distance_of_b(nb, std::numeric_limits<float>::max());
  std::vector<int> best_a_of_b(nb, -1);
  std::vector<int> in_band(nb);  // its first `count`
  std::vector<float> distances(nb);  // of a's keypoint to each of those
  for (int i = 0; i < na; ++i) {
    const Eigen::Vector3d line = essential * rays_a[i];
    std::size_t count = 0;
    if (std::isinf(band)) {
      for (int k = 0; k < nb; ++k) in_band[count++] = k;
    } else {
      const float l0 = static_cast<float>(line.x()), l1 = static_cast<float>(line.y()), l2 = static_cast<float>(line.z());
      const float limit = static_cast<float>(band * line.head<2>().norm());
      // The line is l_u u + l_v v + l_2 = 0 in (u, v); |l_u u + l_v v + l_2| <= limit bounds v
      // at each end of b's u extent.
      const double l_u = along.dot(line.head<2>()), l_v = across.dot(line.head<2>());
      int first = 0, last = nb;
      const double bound = limit + 1e-5 * (std::abs(line.z()) + line.head<2>().norm());
      if (std::abs(l_v) > 1e-9 * line.head<2>().norm()) {
        const double v1 = -(line.z() + l_u * u_min) / l_v, v2 = -(line.z() + l_u * u_max) / l_v;
        const double reach = bound / std::abs(l_v);
        first = static_cast<int>(std::lower_bound(v_sorted.begin(), v_sorted.end(), std::min(v1, v2) - reach) - v_sorted.begin());
        last = static_cast<int>(std::upper_bound(v_sorted.begin(), v_sorted.end(), std::max(v1, v2) + reach) - v_sorted.begin());
      }
      for (int k = first; k < last; ++k) offset[k] = std::abs(l0 * xb[k] + l1 * yb[k] + l2);
      // Without a branch: the keypoints in the band are in no order a predictor learns.
      for (int k = first; k < last; ++k) {
        in_band[count] = k;
        count += offset[k] <= limit;
      }
    }
    const std::int16_t* da = a.descriptors.ptr<std::int16_t>(i);
    const float inverse_norm_a = a.inverse_norms[i];
    // |da - db|^2 of the unit descriptors from the exact dot products of SIFT's integers (the
    // compiler makes them pmaddwd: 8 products an instruction, against 4 of float's), all of the
    // band first, then the comparisons.
    for (std::size_t c = 0; c < count; ++c) {
      const int k = in_band[c];
      const std::int32_t dot = DescriptorDot(da, descriptors_b.ptr<std::int16_t>(k));
      distances[c] = 2 - 2 * static_cast<float>(dot) * inverse_norm_a * inverse_norm_b[k];
    }
    float best = std::numeric_limits<float>::max(), second = best;
    int best_k = -1;
    for (std::size_t c = 0; c < count; ++c) {
      const int k = in_band[c];
      const float distance = distances[c];
      if (distance < best) {
        second = best;
        best = distance;
        best_k = k;
      } else if (distance < second) {
        second = distance;
      }
      if (distance < best_distance_of_b[k]) {
        best_distance_of_b[k] = distance;
        best_a_of_b[k] = i;
      }
    }
    if (best_k >= 0 && best < max_ratio_squared * second) best_of_a[i] = best_k;
  }
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < na; ++i) {
    if (best_of_a[i] >= 0 && best_a_of_b[best_of_a[i]] == i) candidates.emplace_back(i, order[best_of_a[i]]);
  }
  if (static_cast<int>(candidates.size()) < options.min_inliers) return {};
  // Geometric verification on undistorted coordinates in a shared virtual camera.
  const double focal = std::sqrt(camera_a.fx * camera_a.fy);
  std::vector<cv::Point2d> pa, pb;
  for (const auto& [i, j] : candidates) {
    pa.emplace_back(focal * rays_a[i].x(), focal * rays_a[i].y());
    pb.emplace_back(focal * rays_b[j].x(), focal * rays_b[j].y());
  }
  cv::Mat inliers;
  // OpenCV's RANSAC seeds a generator of its own on every call (cv::theRNG() does not enter), so
  // the inliers depend only on the two frames' candidates.
  const cv::Mat found = cv::findEssentialMat(pa, pb, focal, cv::Point2d(0, 0), cv::RANSAC, 0.999,
                                             options.ransac_threshold_px * ImageScale(camera_b), inliers);
  if (found.empty() || found.rows != 3) return {};
  std::vector<std::pair<int, int>> matches;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (inliers.at<uchar>(static_cast<int>(k))) matches.push_back(candidates[k]);
  }
  if (static_cast<int>(matches.size()) < options.min_inliers) return {};
  return matches;
}

}  // namespace mvf
