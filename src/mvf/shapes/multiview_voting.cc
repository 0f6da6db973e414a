#include "mvf/shapes/multiview_voting.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>

#include <open3d/geometry/PointCloud.h>

#include "mvf/geometry/cell_key.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

std::vector<InstancePoints> UnprojectInstances(int view, const ViewSurface& surface,
                                               const std::vector<SegmentedInstance>& instances, int border_px) {
  std::vector<InstancePoints> out;
  for (const SegmentedInstance& instance : instances) {
    InstancePoints points{view, instance.label, instance.score, {}, {}};
    const cv::Mat interior = MaskInterior(instance.mask, border_px);
    for (int v = 0; v < interior.rows; ++v) {
      const uchar* m = interior.ptr<uchar>(v);
      for (int u = 0; u < instance.mask.cols; ++u) {
        if (!m[u]) continue;
        const cv::Vec3f& p = surface.points.at<cv::Vec3f>(v, u);
        const cv::Vec3f& n = surface.normals.at<cv::Vec3f>(v, u);
        points.points.emplace_back(p[0], p[1], p[2]);
        points.normals.emplace_back(n[0], n[1], n[2]);
      }
    }
    out.push_back(std::move(points));
  }
  return out;
}

MVF_DEFINE_OPTIONS_JSON(MultiViewVotingOptions, method, voxel_size_m, min_overlap, dbscan_eps_m, dbscan_min_points, nms_overlap, min_views, min_voxel_votes, min_voxels, min_view_share)

bool MultiViewVotingOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("voxel_size_m", voxel_size_m, 0)
      .InOpenClosed("min_overlap", min_overlap, 0.0, 1.0)
      .Greater("dbscan_eps_m", dbscan_eps_m, 0)
      .AtLeast("dbscan_min_points", dbscan_min_points, 1)
      .InOpenClosed("nms_overlap", nms_overlap, 0.0, 1.0)
      .AtLeast("min_views", min_views, 1)
      .AtLeast("min_voxel_votes", min_voxel_votes, 1)
      .AtLeast("min_voxels", min_voxels, 1)
      .InRange("min_view_share", min_view_share, 0.0, 1.0);
}

namespace {

using Key = std::int64_t;

Key VoxelKey(const Eigen::Vector3f& p, double voxel) { return CellKey(GridCell(p, voxel)); }

struct Voxel {
  int votes = 0;  // instances (sequential) that put points here
  int count = 0;  // points
  Eigen::Vector3f sum_point = Eigen::Vector3f::Zero();
  Eigen::Vector3f sum_normal = Eigen::Vector3f::Zero();
  std::array<double, 7> label_votes{};  // majority voting only, by PS-CNN class id
  std::set<int> views;                   // majority voting only
};
using VoxelMap = std::unordered_map<Key, Voxel>;

void AddPoints(const InstancePoints& instance, double voxel_size, VoxelMap* voxels) {
  for (std::size_t i = 0; i < instance.points.size(); ++i) {
    Voxel& voxel = (*voxels)[VoxelKey(instance.points[i], voxel_size)];
    ++voxel.count;
    voxel.sum_point += instance.points[i];
    voxel.sum_normal += instance.normals[i];
  }
}

// Labels of DBSCAN (Open3D) over the voxel means of `keys`; -1 = noise.
std::vector<int> Cluster(const VoxelMap& voxels, const std::vector<Key>& keys, const MultiViewVotingOptions& options) {
  open3d::geometry::PointCloud cloud;
  cloud.points_.reserve(keys.size());
  for (Key key : keys) {
    const Voxel& v = voxels.at(key);
    cloud.points_.push_back((v.sum_point / static_cast<float>(v.count)).cast<double>());
  }
  return cloud.ClusterDBSCAN(options.dbscan_eps_m, options.dbscan_min_points);
}

// Keys of the largest DBSCAN cluster among `keys`.
std::vector<Key> LargestCluster(const VoxelMap& voxels, const std::vector<Key>& keys,
                                const MultiViewVotingOptions& options) {
  if (keys.empty()) return {};
  const std::vector<int> labels = Cluster(voxels, keys, options);
  std::map<int, int> sizes;
  for (int label : labels) {
    if (label >= 0) ++sizes[label];
  }
  if (sizes.empty()) return {};
  const int best = std::max_element(sizes.begin(), sizes.end(), [](const auto& a, const auto& b) {
                     return a.second < b.second;
                   })->first;
  std::vector<Key> out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (labels[i] == best) out.push_back(keys[i]);
  }
  return out;
}

MergedObject ToMerged(const VoxelMap& voxels, const std::vector<Key>& keys, const std::array<double, 7>& label_votes,
                      int views) {
  MergedObject object;
  const auto best = std::max_element(label_votes.begin(), label_votes.end());
  double total = 0;
  for (double v : label_votes) total += v;
  object.label = static_cast<PrimitiveClass>(best - label_votes.begin());
  object.label_share = total > 0 ? *best / total : 0;
  object.views = views;
  for (Key key : keys) {
    const Voxel& v = voxels.at(key);
    object.points.push_back((v.sum_point / static_cast<float>(v.count)).cast<double>());
    const Eigen::Vector3f n = v.sum_normal;
    object.normals.push_back(n.norm() > 1e-6f ? Eigen::Vector3d(n.normalized().cast<double>()) : Eigen::Vector3d::Zero());
  }
  return object;
}

struct Track {
  VoxelMap voxels;
  std::array<double, 7> label_votes{};
  std::set<int> views;
  bool alive = true;
  // `other`'s class votes and views, as this object's (it is the same object).
  void TakeVotesOf(const Track& other) {
    for (int c = 0; c < 7; ++c) label_votes[c] += other.label_votes[c];
    views.insert(other.views.begin(), other.views.end());
  }
};

MultiViewVotingResult VoteSequential(const std::vector<InstancePoints>& instances, const MultiViewVotingOptions& options) {
  MultiViewVotingResult result;
  std::vector<Track> tracks;
  std::size_t begin = 0;
  while (begin < instances.size()) {
    const int view = instances[begin].view;
    std::size_t end = begin;
    while (end < instances.size() && instances[end].view == view) ++end;
    std::set<std::size_t> updated;
    for (std::size_t k = begin; k < end; ++k) {
      const InstancePoints& instance = instances[k];
      VoxelMap own;
      AddPoints(instance, options.voxel_size_m, &own);
      if (own.empty()) continue;
      // The object already holding most of this instance's voxels.
      std::vector<std::size_t> shared(tracks.size(), 0);
      for (const auto& [key, voxel] : own) {
        for (std::size_t t = 0; t < tracks.size(); ++t) shared[t] += tracks[t].alive && tracks[t].voxels.count(key);
      }
      std::size_t best = tracks.size();
      for (std::size_t t = 0; t < tracks.size(); ++t) {
        if (tracks[t].alive && (best == tracks.size() || shared[t] > shared[best])) best = t;
      }
      if (best < tracks.size() && shared[best] < options.min_overlap * own.size()) best = tracks.size();
      // Young objects (seen in fewer than min_views views) that lie mostly (nms_overlap) inside
      // this instance are pieces of the object it sees whole, which earlier views saw in parts
      // (the first views of a tall can, cut in bands, each under min_overlap of the whole: the
      // views that see it whole found nothing left to claim and the can was lost).
      // Established objects are not pieces: an instance of two touching objects does not join them.
      std::vector<std::size_t> pieces;
      for (std::size_t t = 0; t < tracks.size(); ++t) {
        if (t == best || !tracks[t].alive || static_cast<int>(tracks[t].views.size()) >= options.min_views) continue;
        if (shared[t] >= options.nms_overlap * tracks[t].voxels.size()) pieces.push_back(t);
      }
      if (best == tracks.size()) {
        tracks.emplace_back();
        best = tracks.size() - 1;
      }
      Track& track = tracks[best];
      for (const std::size_t t : pieces) {
        Track& piece = tracks[t];
        for (auto& [key, voxel] : piece.voxels) track.voxels.emplace(key, voxel);
        track.TakeVotesOf(piece);
        piece.voxels.clear();
        piece.alive = false;
      }
      for (auto& [key, voxel] : own) {
        const bool elsewhere = std::any_of(tracks.begin(), tracks.end(), [&](const Track& other) {
          return &other != &track && other.alive && other.voxels.count(key);
        });
        if (elsewhere) continue;
        // One vote per instance; the voxel's point is the mean of all its points.
        Voxel& target = track.voxels[key];
        ++target.votes;
        target.count += voxel.count;
        target.sum_point += voxel.sum_point;
        target.sum_normal += voxel.sum_normal;
      }
      track.label_votes[static_cast<int>(instance.label)] += instance.score;
      track.views.insert(view);
      updated.insert(best);
    }
    // DBSCAN on the updated objects, then non-maximum suppression by size.
    for (std::size_t t : updated) {
      Track& track = tracks[t];
      std::vector<Key> keys;
      for (const auto& [key, voxel] : track.voxels) keys.push_back(key);
      std::sort(keys.begin(), keys.end());
      const std::vector<Key> kept = LargestCluster(track.voxels, keys, options);
      VoxelMap filtered;
      for (Key key : kept) filtered.emplace(key, track.voxels.at(key));
      track.voxels = std::move(filtered);
      if (track.voxels.empty()) track.alive = false;
    }
    std::vector<std::size_t> order;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (tracks[t].alive) order.push_back(t);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return tracks[a].voxels.size() > tracks[b].voxels.size(); });
    for (std::size_t i = 0; i < order.size(); ++i) {
      Track& large = tracks[order[i]];
      if (!large.alive) continue;
      for (std::size_t j = i + 1; j < order.size(); ++j) {
        Track& small = tracks[order[j]];
        if (!small.alive) continue;
        std::size_t inside = 0;
        for (const auto& [key, voxel] : small.voxels) inside += large.voxels.count(key);
        if (inside < options.nms_overlap * small.voxels.size()) continue;
        small.alive = false;
        ++result.num_suppressed;
        large.TakeVotesOf(small);
      }
    }
    begin = end;
  }
  for (Track& track : tracks) {
    if (!track.alive || static_cast<int>(track.views.size()) < options.min_views) continue;
    std::vector<Key> keys;
    for (const auto& [key, voxel] : track.voxels) {
      if (voxel.votes >= options.min_voxel_votes) keys.push_back(key);
    }
    std::sort(keys.begin(), keys.end());
    keys = LargestCluster(track.voxels, keys, options);
    if (static_cast<int>(keys.size()) < options.min_voxels) continue;
    result.objects.push_back(ToMerged(track.voxels, keys, track.label_votes, static_cast<int>(track.views.size())));
  }
  return result;
}

MultiViewVotingResult VoteMajority(const std::vector<InstancePoints>& instances, const MultiViewVotingOptions& options) {
  MultiViewVotingResult result;
  VoxelMap voxels;
  for (const InstancePoints& instance : instances) {
    for (std::size_t i = 0; i < instance.points.size(); ++i) {
      Voxel& voxel = voxels[VoxelKey(instance.points[i], options.voxel_size_m)];
      ++voxel.count;
      voxel.sum_point += instance.points[i];
      voxel.sum_normal += instance.normals[i];
      voxel.label_votes[static_cast<int>(instance.label)] += instance.score;
      voxel.views.insert(instance.view);
    }
  }
  // Voxels seen by enough views, grouped by their majority class.
  std::map<int, std::vector<Key>> by_label;
  for (const auto& [key, voxel] : voxels) {
    if (static_cast<int>(voxel.views.size()) < options.min_voxel_votes) continue;
    const int label = static_cast<int>(std::max_element(voxel.label_votes.begin(), voxel.label_votes.end()) -
                                       voxel.label_votes.begin());
    by_label[label].push_back(key);
  }
  for (auto& [label, keys] : by_label) {
    std::sort(keys.begin(), keys.end());
    const std::vector<int> clusters = Cluster(voxels, keys, options);
    std::map<int, std::vector<Key>> members;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (clusters[i] >= 0) members[clusters[i]].push_back(keys[i]);
    }
    for (const auto& [cluster, cluster_keys] : members) {
      if (static_cast<int>(cluster_keys.size()) < options.min_voxels) continue;
      std::set<int> views;
      for (Key key : cluster_keys) views.insert(voxels.at(key).views.begin(), voxels.at(key).views.end());
      if (static_cast<int>(views.size()) < options.min_views) continue;
      std::array<double, 7> votes{};
      for (Key key : cluster_keys) {
        for (int c = 0; c < 7; ++c) votes[c] += voxels.at(key).label_votes[c];
      }
      result.objects.push_back(ToMerged(voxels, cluster_keys, votes, static_cast<int>(views.size())));
    }
  }
  return result;
}

}  // namespace

int FilterByDetectionShare(const std::vector<VirtualView>& views, double min_view_share,
                           std::vector<MergedObject>* objects) {
  const std::size_t before = objects->size();
  std::erase_if(*objects, [&](const MergedObject& object) {
    int seeing = 0;
    for (const VirtualView& view : views) {
      const Rigid3d camera_from_world = view.world_from_camera.Inverse();
      const Camera& c = view.camera;
      std::size_t visible = 0;
      for (const Eigen::Vector3d& p_in_world : object.points) {
        const Eigen::Vector3d p = camera_from_world * p_in_world;
        if (p.z() <= 0) continue;
        const int u = static_cast<int>(std::lround(c.fx * p.x() / p.z() + c.cx));
        const int v = static_cast<int>(std::lround(c.fy * p.y() / p.z() + c.cy));
        if (u < 0 || v < 0 || u >= c.width || v >= c.height) continue;
        const float d = view.depth.at<float>(v, u);
        visible += d > 0 && std::abs(d - p.z()) < 0.02 * p.z();
      }
      seeing += 3 * visible >= object.points.size();
    }
    return object.views < min_view_share * seeing;
  });
  return static_cast<int>(before - objects->size());
}

std::vector<int> AssignToObjects(const PointCloud& cloud, const std::vector<MergedObject>& objects, double voxel_size_m) {
  std::unordered_map<Key, int> owner;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    // Each merged point is its voxel's mean, so it lies in that voxel.
    for (const Eigen::Vector3d& p : objects[k].points) owner.emplace(VoxelKey(p.cast<float>(), voxel_size_m), static_cast<int>(k));
  }
  std::vector<int> assigned(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto it = owner.find(VoxelKey(cloud.points[i], voxel_size_m));
    if (it != owner.end()) assigned[i] = it->second;
  }
  return assigned;
}

MultiViewVotingResult VoteMultiView(const std::vector<InstancePoints>& instances, const MultiViewVotingOptions& options) {
  THROW_CHECK_OPTIONS(options);
  for (std::size_t k = 1; k < instances.size(); ++k) THROW_CHECK(instances[k].view >= instances[k - 1].view);
  Timer timer;
  MultiViewVotingResult result = options.method == VotingMethod::kSequential ? VoteSequential(instances, options)
                                                                            : VoteMajority(instances, options);
  result.num_instances = static_cast<int>(instances.size());
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
