#include "mvf/ros/ros_messages.h"

#include <cstring>
#include <stdexcept>

namespace mvf {
namespace {

// Reads primitives in the order of a message definition. CDR aligns each primitive to its size,
// counted from the end of the 4-byte encapsulation header; ROS 1 packs them.
class WireReader {
 public:
  WireReader(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context)
      : bytes_(bytes), wire_(wire), context_(context) {
    if (wire_ == RosWire::kCdr) {
      Need(4, "the CDR encapsulation header");
      // Byte 1 is the representation: 0x01 = CDR little endian (0x00 big endian, 0x07+ XCDR2).
      if (bytes_[0] != 0x00 || bytes_[1] != 0x01) {
        Fail("CDR encapsulation " + std::to_string(bytes_[0]) + "," + std::to_string(bytes_[1]) +
             " is not plain little-endian CDR (0,1)");
      }
      origin_ = position_ = 4;
    }
  }

  [[noreturn]] void Fail(const std::string& problem) const { throw std::runtime_error(context_ + ": " + problem); }

  template <class T>
  T Read(const char* what) {
    Align(sizeof(T));
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + position_, sizeof(T));  // the host is little endian (x86, arm64)
    position_ += sizeof(T);
    return value;
  }

  std::string String(const char* what) {
    const std::uint32_t length = Read<std::uint32_t>(what);
    Need(length, what);
    std::size_t chars = length;
    if (wire_ == RosWire::kCdr) {  // the length counts a terminating NUL
      if (length == 0 || bytes_[position_ + length - 1] != 0) Fail(std::string(what) + ": string without its NUL");
      chars = length - 1;
    }
    std::string value(reinterpret_cast<const char*>(bytes_.data() + position_), chars);
    position_ += length;
    return value;
  }

  std::span<const std::uint8_t> ByteSequence(const char* what) {
    const std::uint32_t length = Read<std::uint32_t>(what);
    Need(length, what);
    const std::span<const std::uint8_t> value = bytes_.subspan(position_, length);
    position_ += length;
    return value;
  }

  std::vector<double> DoubleSequence(const char* what) {
    const std::uint32_t count = Read<std::uint32_t>(what);
    if (count > (bytes_.size() - position_) / sizeof(double)) Fail(std::string(what) + ": " + std::to_string(count) + " values run past the message");
    std::vector<double> values(count);
    for (double& value : values) value = Read<double>(what);
    return values;
  }

  RosHeader Header() {
    RosHeader header;
    if (wire_ == RosWire::kRos1) Read<std::uint32_t>("header.seq");
    const std::int64_t seconds = wire_ == RosWire::kRos1 ? std::int64_t{Read<std::uint32_t>("header.stamp")}
                                                         : std::int64_t{Read<std::int32_t>("header.stamp")};
    const std::uint32_t nanoseconds = Read<std::uint32_t>("header.stamp");
    if (nanoseconds >= 1000000000u) Fail("header.stamp: " + std::to_string(nanoseconds) + " nanoseconds (>= 1e9)");
    header.stamp_ns = seconds * 1000000000 + nanoseconds;
    header.frame_id = String("header.frame_id");
    return header;
  }

 private:
  void Align(std::size_t size) {
    if (wire_ != RosWire::kCdr) return;
    const std::size_t offset = (position_ - origin_) % size;
    if (offset != 0) position_ += size - offset;
  }
  void Need(std::size_t count, const std::string& what) const {
    if (position_ > bytes_.size() || count > bytes_.size() - position_) {
      Fail(what + ": the message ends at byte " + std::to_string(bytes_.size()) + ", " + std::to_string(count) +
           " bytes needed at byte " + std::to_string(position_));
    }
  }

  std::span<const std::uint8_t> bytes_;
  RosWire wire_;
  const std::string& context_;
  std::size_t origin_ = 0;
  std::size_t position_ = 0;
};

}  // namespace

std::optional<RosMessageType> RosMessageTypeOf(std::string_view type_name) {
  if (type_name == "sensor_msgs/msg/Image" || type_name == "sensor_msgs/Image") return RosMessageType::kImage;
  if (type_name == "sensor_msgs/msg/CompressedImage" || type_name == "sensor_msgs/CompressedImage") {
    return RosMessageType::kCompressedImage;
  }
  if (type_name == "sensor_msgs/msg/CameraInfo" || type_name == "sensor_msgs/CameraInfo") return RosMessageType::kCameraInfo;
  if (type_name == "tf2_msgs/msg/TFMessage" || type_name == "tf2_msgs/TFMessage" || type_name == "tf/tfMessage") {
    return RosMessageType::kTfMessage;
  }
  if (type_name == "sensor_msgs/msg/Imu" || type_name == "sensor_msgs/Imu") return RosMessageType::kImu;
  return std::nullopt;
}

RosHeader DecodeRosHeader(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context) {
  WireReader reader(bytes, wire, context);
  return reader.Header();
}

RosImage DecodeRosImage(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context) {
  WireReader reader(bytes, wire, context);
  RosImage image;
  image.header = reader.Header();
  image.height = reader.Read<std::uint32_t>("height");
  image.width = reader.Read<std::uint32_t>("width");
  image.encoding = reader.String("encoding");
  reader.Read<std::uint8_t>("is_bigendian");
  image.step = reader.Read<std::uint32_t>("step");
  image.data = reader.ByteSequence("data");
  return image;
}

RosCompressedImage DecodeRosCompressedImage(std::span<const std::uint8_t> bytes, RosWire wire,
                                            const std::string& context) {
  WireReader reader(bytes, wire, context);
  RosCompressedImage image;
  image.header = reader.Header();
  image.format = reader.String("format");
  image.data = reader.ByteSequence("data");
  return image;
}

RosCameraInfo DecodeRosCameraInfo(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context) {
  WireReader reader(bytes, wire, context);
  RosCameraInfo info;
  info.header = reader.Header();
  info.height = reader.Read<std::uint32_t>("height");
  info.width = reader.Read<std::uint32_t>("width");
  info.distortion_model = reader.String("distortion_model");
  info.d = reader.DoubleSequence("d");
  for (double& value : info.k) value = reader.Read<double>("k");
  for (int i = 0; i < 9 + 12; ++i) reader.Read<double>(i < 9 ? "r" : "p");
  info.binning_x = reader.Read<std::uint32_t>("binning_x");
  info.binning_y = reader.Read<std::uint32_t>("binning_y");
  info.roi_x_offset = reader.Read<std::uint32_t>("roi.x_offset");
  info.roi_y_offset = reader.Read<std::uint32_t>("roi.y_offset");
  info.roi_height = reader.Read<std::uint32_t>("roi.height");
  info.roi_width = reader.Read<std::uint32_t>("roi.width");
  reader.Read<std::uint8_t>("roi.do_rectify");
  return info;
}

RosImu DecodeRosImu(std::span<const std::uint8_t> bytes, RosWire wire, const std::string& context) {
  WireReader reader(bytes, wire, context);
  RosImu imu;
  imu.header = reader.Header();
  for (int i = 0; i < 4 + 9 + 3 + 9; ++i) {
    reader.Read<double>(i < 4 ? "orientation" : i < 13 ? "orientation_covariance" : i < 16 ? "angular_velocity"
                                                                                            : "angular_velocity_covariance");
  }
  for (int i = 0; i < 3; ++i) imu.linear_acceleration[i] = reader.Read<double>("linear_acceleration");
  for (int i = 0; i < 9; ++i) reader.Read<double>("linear_acceleration_covariance");
  return imu;
}

std::vector<RosTransform> DecodeRosTfMessage(std::span<const std::uint8_t> bytes, RosWire wire,
                                             const std::string& context) {
  WireReader reader(bytes, wire, context);
  const std::uint32_t count = reader.Read<std::uint32_t>("transforms");
  // Each transform takes at least 7 doubles: a count past that is a corrupt length.
  if (count > bytes.size() / 56) reader.Fail("transforms: " + std::to_string(count) + " transforms run past the message");
  std::vector<RosTransform> transforms(count);
  for (RosTransform& transform : transforms) {
    transform.header = reader.Header();
    transform.child_frame_id = reader.String("child_frame_id");
    Eigen::Vector3d translation;
    for (int i = 0; i < 3; ++i) translation[i] = reader.Read<double>("transform.translation");
    double q[4];
    for (double& value : q) value = reader.Read<double>("transform.rotation");
    const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
    const double norm = rotation.norm();
    if (!(std::abs(norm - 1) < 1e-3)) {
      reader.Fail("transform " + transform.header.frame_id + " -> " + transform.child_frame_id +
                  ": rotation quaternion of norm " + std::to_string(norm) + " (not a rotation)");
    }
    transform.parent_from_child = Rigid3d(rotation, translation);
  }
  return transforms;
}

}  // namespace mvf
