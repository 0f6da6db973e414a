// ROS 2 messages out: a CDR writer (XCDR1, little endian, the layout ros/ros_messages.h reads)
// and the encoders and `ros2msg` schemas of the types an exported scene holds, for MCAP files
// that Foxglove, Rerun and `ros2 bag play` read (ros/mcap_writer.h). The project's own for the
// reason of ros/ros_messages.h; the test reads the bytes back with
// @foxglove/rosmsg2-serialization.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/camera.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/ros/ros_messages.h"

namespace mvf {

class CdrWriter {
 public:
  CdrWriter();  // starts with the encapsulation header 00 01 00 00
  template <class T>
  void Write(T value) {
    Align(sizeof(T));
    const auto* raw = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  void String(std::string_view text);  // u32 length with the NUL, the bytes, the NUL
  void ByteSequence(std::span<const std::uint8_t> data);
  void Header(const RosHeader& header);
  void Pose(const Rigid3d& pose);  // geometry_msgs/Pose: position, orientation (x y z w)
  std::vector<std::uint8_t> Finish() { return std::move(bytes_); }

 private:
  void Align(std::size_t size);
  std::vector<std::uint8_t> bytes_;
};

// The full `ros2msg` text of a type with its dependencies, as rosbag2 embeds it in MCAP; empty
// for a type this file does not write.
std::string_view Ros2MessageDefinition(std::string_view type_name);

std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosTransform>& transforms);
std::vector<std::uint8_t> EncodeCompressedImage(const RosHeader& header, std::string_view format,
                                                std::span<const std::uint8_t> data);
// plumb_bob with the camera's distortion; R identity, P = [K | 0].
std::vector<std::uint8_t> EncodeCameraInfo(const RosHeader& header, const Camera& camera);
// sensor_msgs/Image of 16-bit depth in millimetres ("16UC1", rows packed).
std::vector<std::uint8_t> EncodeDepthImage(const RosHeader& header, int width, int height,
                                           std::span<const std::uint16_t> millimetres);
// sensor_msgs/PointCloud2, one row: x y z (float32), rgb (float32 holding 0x00RRGGBB, as PCL and
// RViz read it), label (uint8); 20 bytes a point.
std::vector<std::uint8_t> EncodePointCloud(const RosHeader& header, const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<Eigen::Vector3f>& colors, const std::vector<std::uint8_t>& labels);
std::vector<std::uint8_t> EncodePoseStamped(const RosHeader& header, const Rigid3d& pose);
std::vector<std::uint8_t> EncodePoseArray(const RosHeader& header, const std::vector<Rigid3d>& poses);

// visualization_msgs/Marker (ROS 2 Humble's definition), the fields an exported scene uses.
struct RosMarker {
  enum Type : std::int32_t { kCube = 1, kCylinder = 3, kMeshResource = 10 };
  std::string ns;
  std::int32_t id = 0;
  Type type = kCube;
  Rigid3d pose;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector4f color = Eigen::Vector4f(0.5f, 0.5f, 0.5f, 1.0f);  // r g b a in [0, 1]
  std::string text;
  std::string mesh_resource;  // e.g. file:///abs/path/mesh.obj
};
std::vector<std::uint8_t> EncodeMarkerArray(const RosHeader& header, const std::vector<RosMarker>& markers);

}  // namespace mvf
