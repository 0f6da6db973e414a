// MCAP files out (https://mcap.dev/spec), as rosbag2's MCAP storage writes them: the ROS 2
// profile, `ros2msg` schemas, `cdr` channels, messages in zstd chunks with their message
// indexes, and a summary section (schemas, channels, statistics, chunk indexes, summary offsets)
// so that readers seek by time. Debian has no MCAP library; the test reads the files with the npm
// package @mcap/core's indexed reader.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mvf/ros/ros_messages.h"

namespace mvf {

struct McapWriterOptions {
  std::size_t chunk_bytes = 4 << 20;  // a chunk is closed once it holds this many bytes of records
  bool compress = true;               // zstd chunks (else uncompressed)
  int zstd_level = 3;
};

class McapWriter {
 public:
  // Writes to a temporary file beside `file`; Close() renames it (nothing is left on failure).
  explicit McapWriter(const std::filesystem::path& file, const McapWriterOptions& options = {});
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // A topic of ROS 2 type `type_name` (its schema from ros/ros_message_writer.h, registered once
  // per type) with the channel's metadata (rosbag2 keeps "offered_qos_profiles" there); returns
  // the channel id.
  std::uint16_t AddChannel(const std::string& topic, const std::string& type_name,
                           const std::map<std::string, std::string>& metadata = {});
  void Write(std::uint16_t channel, RosTimeNs log_time_ns, std::span<const std::uint8_t> cdr);
  // The last chunk, the summary and the footer; then the file takes its name. Throws
  // std::runtime_error naming the file when it cannot be written.
  void Close();

  std::size_t message_count() const { return message_count_; }
  struct ChannelInfo {
    std::string topic, type;
    std::map<std::string, std::string> metadata;
    std::uint64_t messages = 0;
  };
  std::vector<ChannelInfo> Channels() const;  // by id

 private:
  void FlushChunk();
  void Append(std::span<const std::uint8_t> bytes);

  std::filesystem::path file_, temporary_;
  McapWriterOptions options_;
  std::FILE* out_ = nullptr;
  std::uint64_t position_ = 0;
  std::vector<std::uint8_t> summary_schemas_, summary_channels_;  // the records, again for the summary
  std::map<std::string, std::uint16_t> schema_of_type_;
  std::uint16_t channel_count_ = 0;
  std::vector<ChannelInfo> channels_;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts_;
  // The open chunk.
  std::vector<std::uint8_t> chunk_records_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel -> (time, offset)
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::vector<std::uint8_t> chunk_indexes_;  // ChunkIndex records for the summary
  std::size_t chunk_count_ = 0, message_count_ = 0;
  std::uint64_t first_time_ = UINT64_MAX, last_time_ = 0;
  bool closed_ = false;
};

}  // namespace mvf
