// MCAP (https://mcap.dev/spec) as rosbag2 and Foxglove write it: the data section front to back,
// messages inside chunks (uncompressed, lz4 or zstd, each CRC checked) or outside them. The
// summary section and the indexes are not needed for one pass over every message. Written here
// because Debian has no MCAP library; the test reads files written by the npm package @mcap/core.
#include <map>
#include <stdexcept>
#include <vector>

#include "mvf/ros/bag.h"
#include "mvf/ros/byte_cursor.h"
#include "mvf/ros/decompress.h"
#include "mvf/ros/mcap_format.h"
#include "mvf/ros/mapped_file.h"
#include "mvf/ros/ordered_pipeline.h"

namespace mvf {
namespace {

struct Channel {
  std::string topic;
  std::string type;
  RosWire wire = RosWire::kCdr;
  bool known_encoding = false;
};

class McapBag : public Bag {
 public:
  explicit McapBag(const std::filesystem::path& file) : path_(file), file_(file) {
    const std::span<const std::uint8_t> bytes = file_.bytes();
    if (bytes.size() < 8 || std::memcmp(bytes.data(), mcap::kMagic, 8) != 0) {
      throw std::runtime_error(file.string() + ": not an MCAP file (no MCAP magic at its start)");
    }
    if (bytes.size() < 16 || std::memcmp(bytes.data() + bytes.size() - 8, mcap::kMagic, 8) != 0) {
      throw std::runtime_error(file.string() + ": truncated: the MCAP magic that ends the file is missing (the recording did not finish?)");
    }
  }

  const std::filesystem::path& path() const override { return path_; }

  void ForEachMessage(const std::function<void(const BagMessage&)>& visit) const override {
    // The data section's records (up to DataEnd; the summary section repeats what it indexes).
    struct Record {
      std::uint8_t opcode;
      std::span<const std::uint8_t> content;
      std::string where;
    };
    std::vector<Record> records;
    const std::span<const std::uint8_t> bytes = file_.bytes();
    ByteCursor cursor(bytes.subspan(8, bytes.size() - 16), path_.string());
    while (!cursor.done()) {
      const std::size_t at = cursor.position() + 8;
      const std::uint8_t opcode = cursor.Read<std::uint8_t>("record opcode");
      const std::span<const std::uint8_t> content = cursor.Take(cursor.Read<std::uint64_t>("record length"), "record");
      if (opcode == mcap::kDataEnd || opcode == mcap::kFooter) break;
      records.push_back({opcode, content, path_.string() + ": record at byte " + std::to_string(at)});
    }
    std::map<std::uint16_t, std::string> schemas;
    std::map<std::uint16_t, Channel> channels;
    PrepareInParallelConsumeInOrder(
        records.size(),
        [&](std::size_t i) { return records[i].opcode == mcap::kChunk ? OpenChunk(records[i].content, records[i].where) : Chunk{}; },
        [&](std::size_t i, Chunk chunk) {
          if (records[i].opcode != mcap::kChunk) {
            ReadRecord(records[i].opcode, records[i].content, records[i].where, &schemas, &channels, visit);
            return;
          }
          ByteCursor inner(chunk.records, chunk.context);
          while (!inner.done()) {
            const std::size_t at = inner.position();
            const std::uint8_t opcode = inner.Read<std::uint8_t>("record opcode");
            const std::span<const std::uint8_t> record = inner.Take(inner.Read<std::uint64_t>("record length"), "record");
            ReadRecord(opcode, record, chunk.context + ", record at byte " + std::to_string(at), &schemas, &channels, visit);
          }
        });
  }

 private:
  // A chunk's records, decompressed and CRC checked.
  struct Chunk {
    ByteBuffer buffer;  // empty for an uncompressed chunk
    std::span<const std::uint8_t> records;
    std::string context;
  };

  static Chunk OpenChunk(std::span<const std::uint8_t> content, const std::string& where) {
    Chunk chunk;
    chunk.context = where + " (chunk)";
    ByteCursor header(content, chunk.context);
    header.Read<std::uint64_t>("message_start_time");
    header.Read<std::uint64_t>("message_end_time");
    const std::uint64_t size = header.Read<std::uint64_t>("uncompressed_size");
    const std::uint32_t crc = header.Read<std::uint32_t>("uncompressed_crc");
    const std::string compression(header.PrefixedString("compression"));
    chunk.records = header.Take(header.Read<std::uint64_t>("records length"), "records");
    if (compression == "lz4") {
      chunk.buffer = DecompressLz4Frame(chunk.records, size, chunk.context);
      chunk.records = chunk.buffer.bytes();
    } else if (compression == "zstd") {
      chunk.buffer = DecompressZstd(chunk.records, size, chunk.context);
      chunk.records = chunk.buffer.bytes();
    } else if (!compression.empty()) {
      header.Fail("unknown chunk compression '" + compression + "' (known: none, lz4, zstd)");
    } else if (chunk.records.size() != size) {
      header.Fail(std::to_string(chunk.records.size()) + " bytes of records, uncompressed_size says " + std::to_string(size));
    }
    if (crc != 0 && Crc32(chunk.records) != crc) header.Fail("CRC mismatch: the chunk is corrupt");
    return chunk;
  }

  void ReadRecord(std::uint8_t opcode, std::span<const std::uint8_t> content, const std::string& where,
                  std::map<std::uint16_t, std::string>* schemas, std::map<std::uint16_t, Channel>* channels,
                  const std::function<void(const BagMessage&)>& visit) const {
    ByteCursor record(content, where);
    if (opcode == mcap::kSchema) {
      const std::uint16_t id = record.Read<std::uint16_t>("schema id");
      (*schemas)[id] = std::string(record.PrefixedString("schema name"));
    } else if (opcode == mcap::kChannel) {
      const std::uint16_t id = record.Read<std::uint16_t>("channel id");
      const std::uint16_t schema_id = record.Read<std::uint16_t>("schema id");
      Channel channel;
      channel.topic = std::string(record.PrefixedString("topic"));
      const std::string_view encoding = record.PrefixedString("message_encoding");
      channel.known_encoding = encoding == "cdr" || encoding == "ros1";
      channel.wire = encoding == "ros1" ? RosWire::kRos1 : RosWire::kCdr;
      const auto schema = schemas->find(schema_id);
      if (schema_id != 0 && schema == schemas->end()) record.Fail("channel '" + channel.topic + "' names schema " + std::to_string(schema_id) + ", which comes nowhere before it");
      if (schema != schemas->end()) channel.type = schema->second;
      (*channels)[id] = std::move(channel);
    } else if (opcode == mcap::kMessage) {
      const std::uint16_t channel_id = record.Read<std::uint16_t>("channel id");
      record.Read<std::uint32_t>("sequence");
      const std::uint64_t log_time = record.Read<std::uint64_t>("log_time");
      record.Read<std::uint64_t>("publish_time");
      const auto channel = channels->find(channel_id);
      if (channel == channels->end()) record.Fail("message on channel " + std::to_string(channel_id) + ", which comes nowhere before it");
      if (!channel->second.known_encoding) return;  // not a ROS message: never one of ours
      BagMessage message;
      message.topic = channel->second.topic;
      message.type = channel->second.type;
      message.wire = channel->second.wire;
      message.log_time_ns = static_cast<RosTimeNs>(log_time);
      message.data = record.Take(record.remaining(), "message data");
      message.where = where;
      visit(message);
    } else if (opcode == mcap::kHeader) {
      const std::string_view profile = record.PrefixedString("profile");
      if (!profile.empty() && profile != "ros2" && profile != "ros1") record.Fail("MCAP profile '" + std::string(profile) + "' is not ROS (ros2 or ros1)");
    } else if (opcode == 0 || opcode == mcap::kFooter || opcode == mcap::kDataEnd) {
      record.Fail("record opcode " + std::to_string(opcode) + " inside a chunk");
    }
    // Other records (indexes, attachments, metadata, statistics) carry nothing the import needs.
  }

  std::filesystem::path path_;
  MappedFile file_;
};

}  // namespace

std::unique_ptr<Bag> OpenMcap(const std::filesystem::path& file) { return std::make_unique<McapBag>(file); }

}  // namespace mvf
