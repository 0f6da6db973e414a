#include "mvf/recon/matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <opencv2/calib3d.hpp>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/random.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PairSelectionOptions, max_partners, max_view_angle_deg, min_baseline_m)

bool PairSelectionOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("max_partners", max_partners, 1, 50)
      .InOpenClosed("max_view_angle_deg", max_view_angle_deg, 0.0, 90.0)
      .AtLeast("min_baseline_m", min_baseline_m, 0);
}

MVF_DEFINE_OPTIONS_JSON(MatchingOptions, max_ratio, ransac_threshold_px, min_inliers, seed)

bool MatchingOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("max_ratio", max_ratio, 0.0, 1.0)
      .InOpenClosed("ransac_threshold_px", ransac_threshold_px, 0.0, 10.0)
      .AtLeast("min_inliers", min_inliers, 8);
}

double ImageScale(const Camera& camera) { return std::hypot(camera.width, camera.height) / 800.0; }

std::vector<ImagePair> SelectImagePairs(const std::vector<Rigid3d>& world_from_camera, const std::vector<Camera>& cameras,
                                        const PairSelectionOptions& options) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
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
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  THROW_CHECK(band_px > 0);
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

  // For each keypoint of a: best and second-best descriptor distance among b's keypoints in the
  // band. Track the best a for every b for the mutual check.
  // The band test runs on float copies of b's normalised coordinates in a loop of its own, which
  // the compiler vectorises; the descriptors are compared only for b's keypoints in the band.
  std::vector<int> best_of_a(na, -1);
  std::vector<float> best_distance_of_b(nb, std::numeric_limits<float>::max());
  std::vector<int> best_a_of_b(nb, -1);
  std::vector<float> xb(nb), yb(nb), offset(nb);
  for (int j = 0; j < nb; ++j) {
    xb[j] = static_cast<float>(rays_b[j].x());
    yb[j] = static_cast<float>(rays_b[j].y());
  }
  std::vector<int> in_band(nb);  // its first `count`
  for (int i = 0; i < na; ++i) {
    const Eigen::Vector3d line = essential * rays_a[i];
    std::size_t count = 0;
    if (std::isinf(band)) {
      for (int j = 0; j < nb; ++j) in_band[count++] = j;
    } else {
      const float l0 = static_cast<float>(line.x()), l1 = static_cast<float>(line.y()), l2 = static_cast<float>(line.z());
      const float limit = static_cast<float>(band * line.head<2>().norm());
      for (int j = 0; j < nb; ++j) offset[j] = std::abs(l0 * xb[j] + l1 * yb[j] + l2);
      // Without a branch: a sixth of b's keypoints lie in a band, in no order a predictor learns.
      for (int j = 0; j < nb; ++j) {
        in_band[count] = j;
        count += offset[j] <= limit;
      }
    }
    const Eigen::Map<const Eigen::Matrix<float, 128, 1>> da(a.descriptors.ptr<float>(i));
    float best = std::numeric_limits<float>::max(), second = best;
    int best_j = -1;
    for (std::size_t k = 0; k < count; ++k) {
      const int j = in_band[k];
      const Eigen::Map<const Eigen::Matrix<float, 128, 1>> db(b.descriptors.ptr<float>(j));
      // |da - db|^2 of unit descriptors (recon/features.h) from their dot product, with half the
      // arithmetic of the difference's (with the branchless band: matching 1.8 -> 1.3 s of a
      // 60-frame scene, the same matches but for rounding).
      const float distance = 2 - 2 * da.dot(db);
      if (distance < best) {
        second = best;
        best = distance;
        best_j = j;
      } else if (distance < second) {
        second = distance;
      }
      if (distance < best_distance_of_b[j]) {
        best_distance_of_b[j] = distance;
        best_a_of_b[j] = i;
      }
    }
    if (best_j >= 0 && best < max_ratio_squared * second) best_of_a[i] = best_j;
  }
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < na; ++i) {
    if (best_of_a[i] >= 0 && best_a_of_b[best_of_a[i]] == i) candidates.emplace_back(i, best_of_a[i]);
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
  // OpenCV's RANSAC draws from the calling thread's cv::theRNG(), seeded from what the two
  // frames are (their keypoints), not from where they stand in the capture.
  const auto fingerprint = [](const FrameFeatures& features) {
    std::uint64_t hash = features.keypoints.size();
    for (std::size_t k = 0; k < std::min<std::size_t>(features.keypoints.size(), 8); ++k) {
      hash = Rng::DeriveSeed(hash, static_cast<std::uint64_t>(std::llround(64 * features.keypoints[k].x())) * 65536 +
                                       static_cast<std::uint64_t>(std::llround(64 * features.keypoints[k].y())));
    }
    return hash;
  };
  cv::theRNG().state = Rng::DeriveSeed(Rng::DeriveSeed(options.seed, fingerprint(a)), fingerprint(b));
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
