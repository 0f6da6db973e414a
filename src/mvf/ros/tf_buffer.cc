#include "mvf/ros/tf_buffer.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace mvf {
namespace {

std::string Seconds(RosTimeNs stamp_ns) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9f", static_cast<double>(stamp_ns) * 1e-9);
  return text;
}

}  // namespace

std::string TfBuffer::Normalized(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

void TfBuffer::Add(const RosTransform& transform, bool is_static) {
  const std::string child = Normalized(transform.child_frame_id);
  const std::string parent = Normalized(transform.header.frame_id);
  if (child.empty() || parent.empty()) {
    throw std::runtime_error("a transform with an empty frame id ('" + parent + "' -> '" + child + "')");
  }
  auto [found, inserted] = edges_.try_emplace(child);
  Edge& edge = found->second;
  if (inserted) {
    edge.parent = parent;
    edge.is_static = is_static;
  } else if (edge.parent != parent) {
    throw std::runtime_error("frame '" + child + "' has two parents in TF, '" + edge.parent + "' and '" + parent + "'");
  } else if (edge.is_static != is_static) {
    throw std::runtime_error("the edge '" + parent + "' -> '" + child + "' is on both /tf and /tf_static");
  }
  if (is_static) {
    // A static edge holds one transform: the latest one sent (latched publishers repeat it).
    if (edge.samples.empty()) edge.samples.push_back({transform.header.stamp_ns, transform.parent_from_child});
    else if (transform.header.stamp_ns >= edge.samples[0].stamp_ns) edge.samples[0] = {transform.header.stamp_ns, transform.parent_from_child};
    return;
  }
  // Kept sorted by stamp (a bag is nearly in order: the insertion is mostly at the end).
  const auto position = std::upper_bound(edge.samples.begin(), edge.samples.end(), transform.header.stamp_ns,
                                         [](RosTimeNs stamp, const Sample& sample) { return stamp < sample.stamp_ns; });
  edge.samples.insert(position, {transform.header.stamp_ns, transform.parent_from_child});
}

bool TfBuffer::HasFrame(const std::string& frame_id) const {
  const std::string frame = Normalized(frame_id);
  if (edges_.count(frame) > 0) return true;
  return std::any_of(edges_.begin(), edges_.end(), [&](const auto& entry) { return entry.second.parent == frame; });
}

std::size_t TfBuffer::MovingEdgeCount() const {
  return static_cast<std::size_t>(
      std::count_if(edges_.begin(), edges_.end(), [](const auto& entry) { return !entry.second.is_static; }));
}

std::vector<TfBuffer::EdgeInfo> TfBuffer::Edges() const {
  std::vector<EdgeInfo> edges;
  for (const auto& [child, edge] : edges_) {
    edges.push_back({edge.parent, child, edge.is_static, edge.samples.size(), edge.samples.front().stamp_ns, edge.samples.back().stamp_ns});
  }
  return edges;
}

std::vector<std::string> TfBuffer::PathToRoot(const std::string& frame) const {
  std::vector<std::string> path{Normalized(frame)};
  for (auto edge = edges_.find(path[0]); edge != edges_.end(); edge = edges_.find(edge->second.parent)) {
    if (path.size() > edges_.size()) throw std::runtime_error("TF has a cycle through frame '" + path[0] + "'");
    path.push_back(edge->second.parent);
  }
  return path;
}

std::string TfBuffer::Root(const std::string& frame) const { return PathToRoot(frame).back(); }

Rigid3d TfBuffer::EdgeAt(const std::string& child, const Edge& edge, RosTimeNs stamp_ns, double* largest_gap_s) const {
  if (edge.is_static) return edge.samples[0].parent_from_child;
  const std::vector<Sample>& samples = edge.samples;
  const auto after = std::lower_bound(samples.begin(), samples.end(), stamp_ns,
                                      [](const Sample& sample, RosTimeNs stamp) { return sample.stamp_ns < stamp; });
  if (after != samples.end() && after->stamp_ns == stamp_ns) return after->parent_from_child;
  if (after == samples.begin() || after == samples.end()) {
    throw TfExtrapolationError("stamp " + Seconds(stamp_ns) + " s is outside the TF samples of '" + edge.parent + "' -> '" +
                             child + "' [" + Seconds(samples.front().stamp_ns) + ", " + Seconds(samples.back().stamp_ns) +
                             "] s (TF is not extrapolated)");
  }
  const Sample& before = *(after - 1);
  const double gap_s = static_cast<double>(after->stamp_ns - before.stamp_ns) * 1e-9;
  *largest_gap_s = std::max(*largest_gap_s, gap_s);
  const double fraction = static_cast<double>(stamp_ns - before.stamp_ns) / static_cast<double>(after->stamp_ns - before.stamp_ns);
  return Interpolate(before.parent_from_child, after->parent_from_child, fraction);
}

TfLookup TfBuffer::Lookup(const std::string& target, const std::string& source, RosTimeNs stamp_ns) const {
  for (const std::string* frame : {&target, &source}) {
    if (!HasFrame(*frame)) throw std::runtime_error("frame '" + *frame + "' is not in TF");
  }
  const std::vector<std::string> target_path = PathToRoot(target);
  const std::vector<std::string> source_path = PathToRoot(source);
  if (target_path.back() != source_path.back()) {
    throw std::runtime_error("TF does not connect '" + target + "' (tree of '" + target_path.back() + "') and '" + source +
                             "' (tree of '" + source_path.back() + "')");
  }
  // Walk both paths up to their lowest common ancestor.
  std::size_t t = target_path.size(), s = source_path.size();
  while (t > 0 && s > 0 && target_path[t - 1] == source_path[s - 1]) { --t; --s; }
  TfLookup lookup;
  Rigid3d ancestor_from_source, ancestor_from_target;
  for (std::size_t i = s; i-- > 0;) {
    const Edge& edge = edges_.at(source_path[i]);
    ancestor_from_source = ancestor_from_source * EdgeAt(source_path[i], edge, stamp_ns, &lookup.largest_gap_s);
  }
  for (std::size_t i = t; i-- > 0;) {
    const Edge& edge = edges_.at(target_path[i]);
    ancestor_from_target = ancestor_from_target * EdgeAt(target_path[i], edge, stamp_ns, &lookup.largest_gap_s);
  }
  lookup.target_from_source = ancestor_from_target.Inverse() * ancestor_from_source;
  return lookup;
}

}  // namespace mvf
