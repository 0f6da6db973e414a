// ROS 1 bags, format 2.0 (http://wiki.ros.org/Bags/Format/2.0): records of a header of
// `name=value` fields and a data block; messages and their connections inside chunks
// (uncompressed, bz2 or lz4 frames as roslz4 writes them), read front to back. The project's own
// reader rather than Debian's librosbag-storage-dev: that library brings boost, console_bridge
// and roscpp_serialization and still needs the generated C++ message headers to decode, while the
// container is about a hundred lines and the messages share the decoder of ROS 2's CDR
// (import/ros_messages.h). The test reads bags written by python3-rosbag.
#include <cstring>
#include <map>
#include <stdexcept>
#include <vector>

#include "mvf/ros/bag.h"
#include "mvf/ros/byte_cursor.h"
#include "mvf/ros/decompress.h"
#include "mvf/ros/mapped_file.h"
#include "mvf/ros/ordered_pipeline.h"

namespace mvf {
namespace {

constexpr std::string_view kRos1Magic = "#ROSBAG V2.0\n";

enum Op : std::uint8_t { kRos1MessageData = 0x02, kRos1BagHeader = 0x03, kRos1Chunk = 0x05, kRos1Connection = 0x07 };

// The `name=value` fields of a record header.
class RecordHeader {
 public:
  RecordHeader(std::span<const std::uint8_t> bytes, const std::string& where) : where_(where) {
    ByteCursor cursor(bytes, where + " (record header)");
    while (!cursor.done()) {
      const std::span<const std::uint8_t> field = cursor.Take(cursor.Read<std::uint32_t>("field length"), "field");
      const auto* begin = reinterpret_cast<const char*>(field.data());
      const char* equals = static_cast<const char*>(std::memchr(begin, '=', field.size()));
      if (equals == nullptr) cursor.Fail("a header field without '='");
      fields_.emplace(std::string(begin, equals), field.subspan(static_cast<std::size_t>(equals - begin) + 1));
    }
  }
  bool Has(const std::string& name) const { return fields_.count(name) > 0; }
  std::span<const std::uint8_t> Bytes(const std::string& name) const {
    const auto found = fields_.find(name);
    if (found == fields_.end()) throw std::runtime_error(where_ + ": record header lacks the field '" + name + "'");
    return found->second;
  }
  std::string Text(const std::string& name) const {
    const std::span<const std::uint8_t> bytes = Bytes(name);
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  template <class T>
  T Number(const std::string& name) const {
    const std::span<const std::uint8_t> bytes = Bytes(name);
    if (bytes.size() != sizeof(T)) {
      throw std::runtime_error(where_ + ": field '" + name + "' has " + std::to_string(bytes.size()) + " bytes, not " + std::to_string(sizeof(T)));
    }
    T value;
    std::memcpy(&value, bytes.data(), sizeof(T));
    return value;
  }

 private:
  std::string where_;
  std::map<std::string, std::span<const std::uint8_t>, std::less<>> fields_;
};

struct Connection {
  std::string topic, type;
};

class Ros1Bag : public Bag {
 public:
  explicit Ros1Bag(const std::filesystem::path& file) : path_(file), file_(file) {
    const std::span<const std::uint8_t> bytes = file_.bytes();
    if (bytes.size() < kRos1Magic.size() || std::memcmp(bytes.data(), kRos1Magic.data(), kRos1Magic.size()) != 0) {
      throw std::runtime_error(file.string() + ": not a ROS 1 bag of format 2.0 (no '#ROSBAG V2.0' at its start)");
    }
  }

  const std::filesystem::path& path() const override { return path_; }

  void ForEachMessage(const std::function<void(const BagMessage&)>& visit) const override {
    const std::span<const std::uint8_t> bytes = file_.bytes();
    ByteCursor cursor(bytes.subspan(kRos1Magic.size()), path_.string());
    struct Record {
      std::uint8_t op;
      RecordHeader header;
      std::span<const std::uint8_t> data;
      std::string where;
    };
    std::vector<Record> records;  // the chunks and the connections outside them
    bool header_seen = false;
    while (!cursor.done()) {
      const std::size_t at = cursor.position() + kRos1Magic.size();
      const std::string where = path_.string() + ": record at byte " + std::to_string(at);
      const std::span<const std::uint8_t> header_bytes = cursor.Take(cursor.Read<std::uint32_t>("record header length"), "record header");
      const std::span<const std::uint8_t> data = cursor.Take(cursor.Read<std::uint32_t>("record data length"), "record data");
      const RecordHeader header(header_bytes, where);
      const std::uint8_t op = header.Number<std::uint8_t>("op");
      if (!header_seen) {
        if (op != kRos1BagHeader) throw std::runtime_error(where + ": the first record is not the bag header");
        const std::uint64_t index_position = header.Number<std::uint64_t>("index_pos");
        if (index_position == 0) {
          throw std::runtime_error(path_.string() + ": the bag was not closed (index_pos = 0): the recording did not finish; `rosbag reindex` repairs it");
        }
        if (index_position >= bytes.size()) {
          throw std::runtime_error(path_.string() + ": truncated: the index should start at byte " + std::to_string(index_position) +
                                   ", the file has " + std::to_string(bytes.size()));
        }
        header_seen = true;
      } else if (op == kRos1Chunk || op == kRos1Connection) {
        records.push_back({op, header, data, where});
      }
      // Index data (0x04) and chunk info (0x06) records only index what the chunks hold.
    }
    std::map<std::uint32_t, Connection> connections;
    PrepareInParallelConsumeInOrder(
        records.size(),
        [&](std::size_t i) { return records[i].op == kRos1Chunk ? OpenChunk(records[i].header, records[i].data, records[i].where) : Chunk{}; },
        [&](std::size_t i, Chunk chunk) {
          if (records[i].op == kRos1Connection) AddConnection(records[i].header, records[i].data, records[i].where, &connections);
          else ReadChunk(chunk, &connections, visit);
        });
  }

 private:
  static void AddConnection(const RecordHeader& header, std::span<const std::uint8_t> data, const std::string& where,
                            std::map<std::uint32_t, Connection>* connections) {
    const RecordHeader fields(data, where + " (connection)");
    (*connections)[header.Number<std::uint32_t>("conn")] = {header.Text("topic"), fields.Text("type")};
  }

  // A chunk's records, decompressed.
  struct Chunk {
    ByteBuffer buffer;  // empty for an uncompressed chunk
    std::span<const std::uint8_t> records;
    std::string context;
  };

  static Chunk OpenChunk(const RecordHeader& header, std::span<const std::uint8_t> data, const std::string& where) {
    Chunk chunk;
    const std::string compression = header.Text("compression");
    const std::uint32_t size = header.Number<std::uint32_t>("size");
    chunk.context = where + " (" + compression + " chunk)";
    chunk.records = data;
    if (compression == "bz2") {
      chunk.buffer = DecompressBz2(data, size, chunk.context);
      chunk.records = chunk.buffer.bytes();
    } else if (compression == "lz4") {
      chunk.buffer = DecompressLz4Frame(data, size, chunk.context);
      chunk.records = chunk.buffer.bytes();
    } else if (compression != "none") {
      throw std::runtime_error(chunk.context + ": unknown chunk compression (known: none, bz2, lz4)");
    } else if (data.size() != size) {
      throw std::runtime_error(chunk.context + ": " + std::to_string(data.size()) + " bytes, the header says " + std::to_string(size));
    }
    return chunk;
  }

  static void ReadChunk(const Chunk& chunk, std::map<std::uint32_t, Connection>* connections,
                        const std::function<void(const BagMessage&)>& visit) {
    const std::string& context = chunk.context;
    ByteCursor cursor(chunk.records, context);
    std::string message_where;
    while (!cursor.done()) {
      message_where = context + ", record at byte " + std::to_string(cursor.position());
      const std::span<const std::uint8_t> record_header = cursor.Take(cursor.Read<std::uint32_t>("record header length"), "record header");
      const std::span<const std::uint8_t> record_data = cursor.Take(cursor.Read<std::uint32_t>("record data length"), "record data");
      const RecordHeader fields(record_header, message_where);
      const std::uint8_t op = fields.Number<std::uint8_t>("op");
      if (op == kRos1Connection) {
        AddConnection(fields, record_data, message_where, connections);
        continue;
      }
      if (op != kRos1MessageData) continue;
      const auto connection = connections->find(fields.Number<std::uint32_t>("conn"));
      if (connection == connections->end()) throw std::runtime_error(message_where + ": a message on a connection defined nowhere before it");
      const std::uint64_t time = fields.Number<std::uint64_t>("time");
      BagMessage message;
      message.topic = connection->second.topic;
      message.type = connection->second.type;
      message.wire = RosWire::kRos1;
      message.log_time_ns = static_cast<RosTimeNs>(time & 0xffffffffu) * 1000000000 + static_cast<RosTimeNs>(time >> 32);
      message.data = record_data;
      message.where = message_where;
      visit(message);
    }
  }

  std::filesystem::path path_;
  MappedFile file_;
};

}  // namespace

std::unique_ptr<Bag> OpenRos1Bag(const std::filesystem::path& file) { return std::make_unique<Ros1Bag>(file); }

}  // namespace mvf
