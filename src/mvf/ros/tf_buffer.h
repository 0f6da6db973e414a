// A ROS TF tree over a whole recording: static edges (/tf_static) and moving edges (/tf) with
// every sample, looked up at any stamp inside each moving edge's samples by interpolation
// (translation linear, rotation slerp) and never extrapolated. tf2's BufferCore does the same
// with a cache window; a recording is read once, so here every sample is kept. Frame ids are
// compared without a leading '/' (ROS 1's tf wrote "/base_link"; tf2 strips it the same way).
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "mvf/geometry/rigid3d.h"
#include "mvf/ros/ros_messages.h"

namespace mvf {

// A lookup at a stamp outside a moving edge's samples (TF is not extrapolated).
class TfExtrapolationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TfLookup {
  Rigid3d target_from_source;
  // The longest interval between the two samples a moving edge was interpolated between
  // (0 when every edge on the path is static or hit a sample exactly).
  double largest_gap_s = 0;
};

class TfBuffer {
 public:
  // Adds one transform; `is_static` for /tf_static. Throws std::runtime_error naming both
  // parents when a frame gets a second parent, or a frame that is both static and moving.
  void Add(const RosTransform& transform, bool is_static);

  // target_from_source at `stamp_ns`, composed along the tree through the frames' common
  // ancestor. Throws std::runtime_error saying which frame is unknown, that the two frames are
  // not connected (naming each one's root); throws TfExtrapolationError saying which moving edge
  // has no samples around the stamp (with its sample range).
  TfLookup Lookup(const std::string& target, const std::string& source, RosTimeNs stamp_ns) const;

  // `frame` without its leading '/', as the buffer keeps it.
  static std::string Normalized(const std::string& frame);
  // The root of the tree `frame` belongs to (the frame itself when it has no parent).
  std::string Root(const std::string& frame) const;
  bool HasFrame(const std::string& frame) const;
  std::size_t EdgeCount() const { return edges_.size(); }
  std::size_t MovingEdgeCount() const;

  struct EdgeInfo {
    std::string parent, child;
    bool is_static = false;
    std::size_t samples = 0;
    RosTimeNs first_ns = 0, last_ns = 0;
  };
  // Every edge, by child frame name.
  std::vector<EdgeInfo> Edges() const;

 private:
  struct Sample {
    RosTimeNs stamp_ns;
    Rigid3d parent_from_child;
  };
  struct Edge {
    std::string parent;
    bool is_static = false;
    std::vector<Sample> samples;  // sorted by stamp
  };
  // parent_from_child of `child`'s edge at the stamp; updates `largest_gap_s`.
  Rigid3d EdgeAt(const std::string& child, const Edge& edge, RosTimeNs stamp_ns, double* largest_gap_s) const;
  std::vector<std::string> PathToRoot(const std::string& frame) const;

  std::map<std::string, Edge> edges_;  // by child frame
};

}  // namespace mvf
