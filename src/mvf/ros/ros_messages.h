// The five ROS message types a recording of a wrist camera needs, decoded from their wire bytes:
// ROS 2's CDR (XCDR1, little endian, as rosbag2 stores it) and ROS 1's serialisation (the same
// fields in the same order, without alignment and without the strings' terminating NUL).
// Debian 12 has no ROS 2 packages, and ROS 1's C++ message libraries would bring boost and the
// whole roscpp serialisation for five flat types, so this small reader is the project's own; its
// test decodes bytes written by @foxglove/rosmsg2-serialization and python3-rosbag.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mvf/geometry/rigid3d.h"

namespace mvf {

enum class RosWire { kCdr, kRos1 };

// A ROS time in nanoseconds since the epoch of the recording's clock.
using RosTimeNs = std::int64_t;

struct RosHeader {
  RosTimeNs stamp_ns = 0;
  std::string frame_id;
};

// sensor_msgs/Image: `data` points into the message bytes it was decoded from.
struct RosImage {
  RosHeader header;
  std::uint32_t height = 0, width = 0, step = 0;
  std::string encoding;
  std::span<const std::uint8_t> data;
};

// sensor_msgs/CompressedImage: `data` points into the message bytes (jpeg or png as sent).
struct RosCompressedImage {
  RosHeader header;
  std::string format;
  std::span<const std::uint8_t> data;
};

struct RosCameraInfo {
  RosHeader header;
  std::uint32_t height = 0, width = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};
  std::uint32_t binning_x = 0, binning_y = 0;
  std::uint32_t roi_x_offset = 0, roi_y_offset = 0, roi_height = 0, roi_width = 0;
};

// One geometry_msgs/TransformStamped: parent_from_child at the stamp.
struct RosTransform {
  RosHeader header;  // frame_id = the parent
  std::string child_frame_id;
  Rigid3d parent_from_child;
};

// sensor_msgs/Imu: its accelerometer (the specific force, m/s^2, in header.frame_id: at rest it
// points up); the orientation and the rates are not read.
struct RosImu {
  RosHeader header;
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
};

// The message types this reader knows, by their ROS 2 or ROS 1 names ("sensor_msgs/msg/Image"
// or "sensor_msgs/Image"); nullopt for any other type.
enum class RosMessageType { kImage, kCompressedImage, kCameraInfo, kTfMessage, kImu };
std::optional<RosMessageType> RosMessageTypeOf(std::string_view type_name);

// Each decoder throws std::runtime_error "CONTEXT: PROBLEM" for bytes that end early, a CDR
// encapsulation other than little-endian plain CDR, or a length that runs past the message.
RosHeader DecodeRosHeader(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context);
RosImage DecodeRosImage(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context);
RosCompressedImage DecodeRosCompressedImage(std::span<const std::uint8_t> bytes, RosWire wire,
                                            const std::string& context);
RosCameraInfo DecodeRosCameraInfo(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context);
RosImu DecodeRosImu(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context);
// tf2_msgs/TFMessage (ROS 1: tf2_msgs/TFMessage or tf/tfMessage).
std::vector<RosTransform> DecodeRosTfMessage(std::span<const std::uint8_t> bytes, RosWire wire,
                                             const std::string& context);

}  // namespace mvf
