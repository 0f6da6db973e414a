#include "mvf/objects/point_pair_features.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <Eigen/Geometry>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "mvf/geometry/cell_key.h"
#include "mvf/geometry/mesh.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {
namespace {

// The feature of a pair before quantisation: distance over the step, then the three angles over
// pi / bins (so each integer part is a bin).
struct Feature {
  float distance, angle1, angle2, angle3;
};

bool PairFeature(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2, const Eigen::Vector3f& n2,
                 float inverse_step, float inverse_angle_bin, Feature* feature) {
  const Eigen::Vector3f d = p2 - p1;
  const float distance = d.norm();
  if (distance < 1e-6f) return false;
  const Eigen::Vector3f unit = d / distance;
  const auto angle = [](float cosine) { return std::acos(std::clamp(cosine, -1.0f, 1.0f)); };
  *feature = {distance * inverse_step, angle(n1.dot(unit)) * inverse_angle_bin, angle(n2.dot(unit)) * inverse_angle_bin,
              angle(n1.dot(n2)) * inverse_angle_bin};
  return true;
}

// Both points on one plane: parallel normals (within one angle bin), each perpendicular to the
// line between them (within one bin of pi / 2).
bool Coplanar(const Feature& f, int bins) {
  const float half = 0.5f * static_cast<float>(bins);
  return f.angle3 < 1.0f && std::abs(f.angle1 - half) < 1.0f && std::abs(f.angle2 - half) < 1.0f;
}

// The transform that moves `p` to the origin and turns `n` onto +x.
Rigid3d ToLocal(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  const Eigen::Quaterniond rotation = Eigen::Quaterniond::FromTwoVectors(n.cast<double>(), Eigen::Vector3d::UnitX());
  return Rigid3d(rotation, -(rotation * p.cast<double>()));
}

// The angle about x that turns `q` (in a point's local frame) into the half-plane y > 0, z = 0.
float AlphaOf(const Rigid3d& local, const Eigen::Vector3f& q) {
  const Eigen::Vector3d v = local * q.cast<double>();
  return static_cast<float>(std::atan2(-v.z(), v.y()));
}

// The bins a quantised value looks up: its own, and the neighbour it is within a quarter bin of
// (Vidal et al. 2018), clamped to [0, count).
int NeighbourBins(float value, int count, bool spread, int bins[2]) {
  const int bin = std::min(static_cast<int>(value), count - 1);
  bins[0] = bin;
  if (!spread) return 1;
  const float fraction = value - static_cast<float>(bin);
  if (fraction < 0.25f && bin > 0) {
    bins[1] = bin - 1;
    return 2;
  }
  if (fraction > 0.75f && bin + 1 < count) {
    bins[1] = bin + 1;
    return 2;
  }
  return 1;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(PointPairOptions, sampling, angle_bins, spread_votes, skip_coplanar_pairs, reference_stride, cluster_translation, cluster_rotation_deg)

bool PointPairOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("sampling", sampling, 0.0, 0.5)
      .InRange("angle_bins", angle_bins, 6, 180)
      .AtLeast("reference_stride", reference_stride, 1)
      .InOpenClosed("cluster_translation", cluster_translation, 0.0, 1.0)
      .InOpenClosed("cluster_rotation_deg", cluster_rotation_deg, 0.0, 180.0);
}

void VoxelDownsample(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals, double cell,
                     std::vector<Eigen::Vector3f>* out_points, std::vector<Eigen::Vector3f>* out_normals) {
  THROW_CHECK(points.size() == normals.size() && cell > 0);
  const auto cell_key = [&](const Eigen::Vector3f& p) { return CellKey(GridCell(p, cell)); };
  std::unordered_map<std::int64_t, int> index_of;
  std::vector<Eigen::Vector3f> sum_points, sum_normals;
  std::vector<int> counts;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [it, added] = index_of.try_emplace(cell_key(points[i]), static_cast<int>(counts.size()));
    if (added) {
      sum_points.push_back(Eigen::Vector3f::Zero());
      sum_normals.push_back(Eigen::Vector3f::Zero());
      counts.push_back(0);
    }
    sum_points[it->second] += points[i];
    sum_normals[it->second] += normals[i];
    ++counts[it->second];
  }
  out_points->clear();
  out_normals->clear();
  for (std::size_t c = 0; c < counts.size(); ++c) {
    const float norm = sum_normals[c].norm();
    if (norm < 0.3f * static_cast<float>(counts[c])) continue;  // the cell's normals disagree: an edge or noise
    out_points->push_back(sum_points[c] / static_cast<float>(counts[c]));
    out_normals->push_back(sum_normals[c] / norm);
  }
}

PointPairModel::PointPairModel(const ObjectModel& model, const PointPairOptions& options)
    : name_(model.name), symmetric_(model.symmetry == Symmetry::kCylindrical), options_(options) {
  THROW_CHECK_OPTIONS(options);
  const Eigen::AlignedBox3d box = model.mesh.BoundingBox();
  diameter_ = box.diagonal().norm();
  centre_ = box.center();
  THROW_CHECK_MSG(diameter_ > 0, << "the mesh of " << model.name << " is empty");
  distance_step_ = options.sampling * diameter_;
  Rng rng(1);
  const SurfaceSamples samples = SampleSurface(model.mesh, distance_step_ / 3, rng);
  VoxelDownsample(samples.points, samples.normals, distance_step_, &points_, &normals_);
  distance_bins_ = static_cast<int>(std::ceil(1.0 / options.sampling)) + 1;
  const int bins = options.angle_bins;
  const float inverse_step = static_cast<float>(1.0 / distance_step_);
  const float inverse_angle_bin = static_cast<float>(bins / std::numbers::pi);
  const std::size_t n = points_.size();
  model_to_local_.resize(n);
  for (std::size_t i = 0; i < n; ++i) model_to_local_[i] = ToLocal(points_[i], normals_[i]);
  // Counting sort of every ordered pair by key into offsets_ / entries_.
  struct Pair {
    int key, model_point;
    float alpha;
  };
  std::vector<Pair> pairs;
  pairs.reserve(n * (n - 1));
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      Feature f;
      if (i == r || !PairFeature(points_[r], normals_[r], points_[i], normals_[i], inverse_step, inverse_angle_bin, &f)) continue;
      const int db = static_cast<int>(f.distance);
      if (db >= distance_bins_ || (options.skip_coplanar_pairs && Coplanar(f, bins))) continue;
      const int key = Key(db, std::min(static_cast<int>(f.angle1), bins - 1), std::min(static_cast<int>(f.angle2), bins - 1),
                          std::min(static_cast<int>(f.angle3), bins - 1));
      pairs.push_back({key, static_cast<int>(r), AlphaOf(model_to_local_[r], points_[i])});
    }
  }
  offsets_.assign(static_cast<std::size_t>(distance_bins_) * bins * bins * bins + 1, 0);
  for (const Pair& p : pairs) ++offsets_[p.key + 1];
  for (std::size_t k = 1; k < offsets_.size(); ++k) offsets_[k] += offsets_[k - 1];
  entries_.resize(pairs.size());
  std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
  for (const Pair& p : pairs) entries_[fill[p.key]++] = {p.model_point, p.alpha};
}

int PointPairModel::Key(int distance_bin, int angle1, int angle2, int angle3) const {
  const int bins = options_.angle_bins;
  return ((distance_bin * bins + angle1) * bins + angle2) * bins + angle3;
}

std::vector<PosePeak> PointPairModel::Match(const std::vector<Eigen::Vector3f>& points,
                                            const std::vector<Eigen::Vector3f>& normals, int max_poses) const {
  THROW_CHECK(points.size() == normals.size());
  const std::size_t n = points.size();
  if (n < 10 || points_.empty()) return {};
  const int bins = options_.angle_bins;
  const int alpha_bins = bins;
  const float inverse_step = static_cast<float>(1.0 / distance_step_);
  const float inverse_angle_bin = static_cast<float>(bins / std::numbers::pi);
  const float max_distance_sq = static_cast<float>(diameter_ * diameter_);
  const double alpha_bin_width = 2 * std::numbers::pi / alpha_bins;
  const std::size_t cells = points_.size() * alpha_bins;
  const std::size_t stride = static_cast<std::size_t>(options_.reference_stride);
  const std::size_t num_references = (n + stride - 1) / stride;

  struct Vote {
    Rigid3d pose;
    int votes = 0;
  };
  std::vector<Vote> peaks(num_references);
  struct Scratch {
    std::vector<int> votes, stamp;
  };
  tbb::combinable<Scratch> scratch;
  tbb::parallel_for(std::size_t{0}, num_references, [&](std::size_t ref) {
    Scratch& s = scratch.local();
    s.votes.assign(cells, 0);
    s.stamp.assign(cells, -1);
    const std::size_t r = ref * stride;
    const Rigid3d scene_to_local = ToLocal(points[r], normals[r]);
    for (std::size_t i = 0; i < n; ++i) {
      if (i == r || (points[i] - points[r]).squaredNorm() > max_distance_sq) continue;
      Feature f;
      if (!PairFeature(points[r], normals[r], points[i], normals[i], inverse_step, inverse_angle_bin, &f)) continue;
      if (options_.skip_coplanar_pairs && Coplanar(f, bins)) continue;
      int db[2], a1[2], a2[2], a3[2];
      const int nd = NeighbourBins(f.distance, distance_bins_, options_.spread_votes, db);
      if (static_cast<int>(f.distance) >= distance_bins_) continue;
      const bool spread = options_.spread_votes;
      const int n1 = NeighbourBins(f.angle1, bins, spread, a1), n2 = NeighbourBins(f.angle2, bins, spread, a2),
                n3 = NeighbourBins(f.angle3, bins, spread, a3);
      const float alpha_scene = AlphaOf(scene_to_local, points[i]);
      for (int x = 0; x < nd; ++x) {
        for (int y = 0; y < n1; ++y) {
          for (int z = 0; z < n2; ++z) {
            for (int w = 0; w < n3; ++w) {
              const int key = Key(db[x], a1[y], a2[z], a3[w]);
              for (int e = offsets_[key]; e < offsets_[key + 1]; ++e) {
                double alpha = entries_[e].alpha - alpha_scene;
                if (alpha < -std::numbers::pi) alpha += 2 * std::numbers::pi;
                if (alpha >= std::numbers::pi) alpha -= 2 * std::numbers::pi;
                const int bin = std::clamp(static_cast<int>((alpha + std::numbers::pi) / alpha_bin_width), 0, alpha_bins - 1);
                const std::size_t cell = static_cast<std::size_t>(entries_[e].model_point) * alpha_bins + bin;
                // A scene pair votes once per cell, however many of its neighbouring bins lead there.
                if (s.stamp[cell] == static_cast<int>(i)) continue;
                s.stamp[cell] = static_cast<int>(i);
                ++s.votes[cell];
              }
            }
          }
        }
      }
    }
    const auto best = std::max_element(s.votes.begin(), s.votes.end());
    if (*best == 0) return;
    const std::size_t cell = static_cast<std::size_t>(best - s.votes.begin());
    const int model_point = static_cast<int>(cell / alpha_bins);
    const double alpha = -std::numbers::pi + (static_cast<double>(cell % alpha_bins) + 0.5) * alpha_bin_width;
    const Rigid3d rx(Eigen::Quaterniond(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
    peaks[ref] = {scene_to_local.Inverse() * rx * model_to_local_[model_point], *best};
  });

  // Greedy pose clustering, strongest peak first.
  std::vector<std::size_t> order(num_references);
  for (std::size_t i = 0; i < num_references; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return peaks[a].votes > peaks[b].votes; });
  const double max_translation = options_.cluster_translation * diameter_;
  std::vector<PosePeak> clusters;
  for (const std::size_t i : order) {
    if (peaks[i].votes == 0) break;
    // The model's centre, not its origin, so that a pose turned about the object does not move far.
    const Eigen::Vector3d centre = peaks[i].pose * centre_;
    bool joined = false;
    for (PosePeak& cluster : clusters) {
      if ((cluster.scene_from_model * centre_ - centre).norm() <= max_translation &&
          RotationDistanceDeg(cluster.scene_from_model, peaks[i].pose, symmetric_) <= options_.cluster_rotation_deg) {
        cluster.votes += peaks[i].votes;
        ++cluster.references;
        joined = true;
        break;
      }
    }
    if (!joined) clusters.push_back({peaks[i].pose, static_cast<double>(peaks[i].votes), 1});
  }
  std::stable_sort(clusters.begin(), clusters.end(), [](const PosePeak& a, const PosePeak& b) { return a.votes > b.votes; });
  if (clusters.size() > static_cast<std::size_t>(max_poses)) clusters.resize(max_poses);
  return clusters;
}

}  // namespace mvf
