// Recordings of ROS topics: ROS 2 bags (a folder with metadata.yaml and its MCAP or sqlite3
// storage files, or one such file) and ROS 1 bags (`#ROSBAG V2.0`). Each is read front to back
// as a stream of messages; the importer (import/bag_import.h) makes two passes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "mvf/ros/ros_messages.h"

namespace mvf {

struct BagMessage {
  std::string_view topic;  // as `ros2 bag info` / `rosbag info` show it, e.g. "/camera/image_raw"
  std::string_view type;   // the ROS type name the bag stores, e.g. "sensor_msgs/msg/Image"
  RosWire wire = RosWire::kCdr;
  RosTimeNs log_time_ns = 0;  // when the recorder received it (not the header stamp)
  std::span<const std::uint8_t> data;  // the serialised message; valid during the visit only
  // "FILE: record N" or "FILE: chunk at byte B, message M", for error messages.
  std::string_view where;
};

class Bag {
 public:
  virtual ~Bag() = default;
  // The file or folder the bag was opened from.
  virtual const std::filesystem::path& path() const = 0;
  // Calls `visit` for every message in storage order. Throws std::runtime_error naming the file
  // and the record for a truncated file, a chunk whose CRC fails, an unknown compression or a
  // record that runs past its end.
  virtual void ForEachMessage(const std::function<void(const BagMessage&)>& visit) const = 0;
};

// A ROS 2 bag: a folder with metadata.yaml (storage `mcap` or `sqlite3`, every file of
// relative_file_paths in order, compressed with zstd per file or per message or not at all), or
// one `.mcap` or `.db3` file. Throws std::runtime_error naming the file for anything else.
std::unique_ptr<Bag> OpenRos2Bag(const std::filesystem::path& path);

// One MCAP file (ROS 2 profile, messages in `cdr`; a `ros1` channel is read as ROS 1 bytes).
std::unique_ptr<Bag> OpenMcap(const std::filesystem::path& file);

// One rosbag2 sqlite3 file (`.db3`).
std::unique_ptr<Bag> OpenSqliteBag(const std::filesystem::path& file);

// A ROS 1 bag, format 2.0, chunks uncompressed, bz2 or lz4.
std::unique_ptr<Bag> OpenRos1Bag(const std::filesystem::path& file);

}  // namespace mvf
