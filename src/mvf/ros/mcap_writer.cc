#include "mvf/ros/mcap_writer.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <unistd.h>
#include <zstd.h>

#include "mvf/ros/decompress.h"
#include "mvf/ros/mcap_format.h"
#include "mvf/ros/ros_message_writer.h"

namespace mvf {
namespace {

// Appends little-endian fields to a record's content. (A std::string holds the bytes: GCC 12
// reports false overflows for the same appends to a std::vector once they are inlined.)
class Record {
 public:
  template <class T>
  Record& Add(T value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
    return *this;
  }
  Record& Text(std::string_view text) {
    Add<std::uint32_t>(static_cast<std::uint32_t>(text.size()));
    bytes_.append(text);
    return *this;
  }
  Record& Bytes(std::span<const std::uint8_t> data) {
    bytes_.append(reinterpret_cast<const char*>(data.data()), data.size());
    return *this;
  }
  // Opcode, u64 length, content, appended to `out`.
  void AppendTo(std::uint8_t opcode, std::vector<std::uint8_t>* out) const {
    std::string record(1, static_cast<char>(opcode));
    const std::uint64_t length = bytes_.size();
    record.append(reinterpret_cast<const char*>(&length), 8);
    out->insert(out->end(), record.begin(), record.end());
    out->insert(out->end(), bytes_.begin(), bytes_.end());
  }
  std::size_t size() const { return bytes_.size(); }
  std::span<const std::uint8_t> bytes() const { return {reinterpret_cast<const std::uint8_t*>(bytes_.data()), bytes_.size()}; }

 private:
  std::string bytes_;
};

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& file, const McapWriterOptions& options)
    : file_(file), temporary_(file.string() + ".writing-" + std::to_string(getpid())), options_(options) {
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  out_ = std::fopen(temporary_.c_str(), "wb");
  if (out_ == nullptr) throw std::runtime_error(file.string() + ": cannot be written (" + std::strerror(errno) + ")");
  Append(mcap::kMagic);
  std::vector<std::uint8_t> header;
  Record().Text("ros2").Text("mvfusion").AppendTo(mcap::kHeader, &header);
  Append(header);
}

McapWriter::~McapWriter() {
  if (closed_) return;
  if (out_ != nullptr) std::fclose(out_);
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

void McapWriter::Append(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;  // (a type's schema is written once: later channels have none)
  if (std::fwrite(bytes.data(), 1, bytes.size(), out_) != bytes.size()) {
    throw std::runtime_error(file_.string() + ": write failed (" + std::strerror(errno) + ")");
  }
  position_ += bytes.size();
}

std::uint16_t McapWriter::AddChannel(const std::string& topic, const std::string& type_name,
                                     const std::map<std::string, std::string>& metadata) {
  const std::string_view definition = Ros2MessageDefinition(type_name);
  if (definition.empty()) throw std::invalid_argument("McapWriter: no schema for type " + type_name);
  std::vector<std::uint8_t> schema_record, channel_record;
  auto [schema, inserted] = schema_of_type_.try_emplace(type_name, static_cast<std::uint16_t>(schema_of_type_.size() + 1));
  if (inserted) {
    Record().Add<std::uint16_t>(schema->second).Text(type_name).Text("ros2msg").Text(definition).AppendTo(mcap::kSchema, &schema_record);
  }
  const std::uint16_t id = channel_count_++;
  Record map;
  for (const auto& [key, value] : metadata) map.Text(key).Text(value);
  Record channel;
  channel.Add<std::uint16_t>(id).Add<std::uint16_t>(schema->second).Text(topic).Text("cdr");
  channel.Add<std::uint32_t>(static_cast<std::uint32_t>(map.size()));
  channel.Bytes(map.bytes());
  channel.AppendTo(mcap::kChannel, &channel_record);
  channels_.push_back({topic, type_name, metadata, 0});
  // Schemas and channels go outside the chunks, before any message that needs them.
  FlushChunk();
  Append(schema_record);
  Append(channel_record);
  summary_schemas_.insert(summary_schemas_.end(), schema_record.begin(), schema_record.end());
  summary_channels_.insert(summary_channels_.end(), channel_record.begin(), channel_record.end());
  channel_message_counts_[id] = 0;
  return id;
}

void McapWriter::Write(std::uint16_t channel, RosTimeNs log_time_ns, std::span<const std::uint8_t> cdr) {
  if (channel >= channel_count_) throw std::invalid_argument("McapWriter: unknown channel " + std::to_string(channel));
  const std::uint64_t time = static_cast<std::uint64_t>(log_time_ns);
  if (chunk_records_.empty()) chunk_start_time_ = chunk_end_time_ = time;
  chunk_start_time_ = std::min(chunk_start_time_, time);
  chunk_end_time_ = std::max(chunk_end_time_, time);
  chunk_index_[channel].emplace_back(time, chunk_records_.size());
  Record record;
  record.Add<std::uint16_t>(channel).Add<std::uint32_t>(static_cast<std::uint32_t>(channel_message_counts_[channel]));
  record.Add<std::uint64_t>(time).Add<std::uint64_t>(time).Bytes(cdr);
  record.AppendTo(mcap::kMessage, &chunk_records_);
  ++channel_message_counts_[channel];
  ++message_count_;
  first_time_ = std::min(first_time_, time);
  last_time_ = std::max(last_time_, time);
  if (chunk_records_.size() >= options_.chunk_bytes) FlushChunk();
}

std::vector<McapWriter::ChannelInfo> McapWriter::Channels() const {
  std::vector<ChannelInfo> channels = channels_;
  for (std::size_t id = 0; id < channels.size(); ++id) channels[id].messages = channel_message_counts_.at(static_cast<std::uint16_t>(id));
  return channels;
}

void McapWriter::FlushChunk() {
  if (chunk_records_.empty()) return;
  std::vector<std::uint8_t> compressed;
  std::span<const std::uint8_t> stored = chunk_records_;
  if (options_.compress) {
    compressed.resize(ZSTD_compressBound(chunk_records_.size()));
    const std::size_t size = ZSTD_compress(compressed.data(), compressed.size(), chunk_records_.data(), chunk_records_.size(), options_.zstd_level);
    if (ZSTD_isError(size)) throw std::runtime_error(file_.string() + ": zstd: " + ZSTD_getErrorName(size));
    compressed.resize(size);
    stored = compressed;
  }
  const std::uint64_t chunk_start = position_;
  std::vector<std::uint8_t> bytes;
  Record()
      .Add<std::uint64_t>(chunk_start_time_)
      .Add<std::uint64_t>(chunk_end_time_)
      .Add<std::uint64_t>(chunk_records_.size())
      .Add<std::uint32_t>(Crc32(chunk_records_))
      .Text(options_.compress ? "zstd" : "")
      .Add<std::uint64_t>(stored.size())
      .Bytes(stored)
      .AppendTo(mcap::kChunk, &bytes);
  const std::uint64_t chunk_length = bytes.size();
  Append(bytes);
  // A message index per channel, right after the chunk.
  const std::uint64_t index_start = position_;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  bytes.clear();
  for (const auto& [channel, entries] : chunk_index_) {
    index_offsets[channel] = index_start + bytes.size();
    Record index;
    index.Add<std::uint16_t>(channel).Add<std::uint32_t>(static_cast<std::uint32_t>(16 * entries.size()));
    for (const auto& [time, offset] : entries) index.Add<std::uint64_t>(time).Add<std::uint64_t>(offset);
    index.AppendTo(mcap::kMessageIndex, &bytes);
  }
  Append(bytes);
  Record chunk_index;
  chunk_index.Add<std::uint64_t>(chunk_start_time_).Add<std::uint64_t>(chunk_end_time_).Add<std::uint64_t>(chunk_start);
  chunk_index.Add<std::uint64_t>(chunk_length).Add<std::uint32_t>(static_cast<std::uint32_t>(10 * index_offsets.size()));
  for (const auto& [channel, offset] : index_offsets) chunk_index.Add<std::uint16_t>(channel).Add<std::uint64_t>(offset);
  chunk_index.Add<std::uint64_t>(bytes.size()).Text(options_.compress ? "zstd" : "");
  chunk_index.Add<std::uint64_t>(stored.size()).Add<std::uint64_t>(chunk_records_.size());
  chunk_index.AppendTo(mcap::kChunkIndex, &chunk_indexes_);
  ++chunk_count_;
  chunk_records_.clear();
  chunk_index_.clear();
}

void McapWriter::Close() {
  FlushChunk();
  std::vector<std::uint8_t> bytes;
  Record().Add<std::uint32_t>(0).AppendTo(mcap::kDataEnd, &bytes);  // no data section CRC
  Append(bytes);
  // Summary: schemas, channels, statistics, chunk indexes, each group located by an offset.
  const std::uint64_t summary_start = position_;
  std::vector<std::uint8_t> summary = summary_schemas_;
  const std::uint64_t channels_start = summary_start + summary.size();
  summary.insert(summary.end(), summary_channels_.begin(), summary_channels_.end());
  const std::uint64_t statistics_start = summary_start + summary.size();
  Record statistics;
  statistics.Add<std::uint64_t>(message_count_).Add<std::uint16_t>(static_cast<std::uint16_t>(schema_of_type_.size()));
  statistics.Add<std::uint32_t>(channel_count_).Add<std::uint32_t>(0).Add<std::uint32_t>(0);
  statistics.Add<std::uint32_t>(static_cast<std::uint32_t>(chunk_count_));
  statistics.Add<std::uint64_t>(message_count_ > 0 ? first_time_ : 0).Add<std::uint64_t>(last_time_);
  statistics.Add<std::uint32_t>(static_cast<std::uint32_t>(10 * channel_message_counts_.size()));
  for (const auto& [channel, count] : channel_message_counts_) statistics.Add<std::uint16_t>(channel).Add<std::uint64_t>(count);
  statistics.AppendTo(mcap::kStatistics, &summary);
  const std::uint64_t chunk_indexes_start = summary_start + summary.size();
  summary.insert(summary.end(), chunk_indexes_.begin(), chunk_indexes_.end());
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  std::vector<std::uint8_t> offsets;
  const auto group = [&](std::uint8_t opcode, std::uint64_t start, std::uint64_t length) {
    if (length > 0) Record().Add<std::uint8_t>(opcode).Add<std::uint64_t>(start).Add<std::uint64_t>(length).AppendTo(mcap::kSummaryOffset, &offsets);
  };
  group(mcap::kSchema, summary_start, channels_start - summary_start);
  group(mcap::kChannel, channels_start, statistics_start - channels_start);
  group(mcap::kStatistics, statistics_start, chunk_indexes_start - statistics_start);
  group(mcap::kChunkIndex, chunk_indexes_start, chunk_indexes_.size());
  summary.insert(summary.end(), offsets.begin(), offsets.end());
  Append(summary);
  bytes.clear();
  Record().Add<std::uint64_t>(summary_start).Add<std::uint64_t>(summary_offset_start).Add<std::uint32_t>(0).AppendTo(mcap::kFooter, &bytes);
  Append(bytes);
  Append(mcap::kMagic);
  if (std::fclose(out_) != 0) {
    out_ = nullptr;
    throw std::runtime_error(file_.string() + ": write failed");
  }
  out_ = nullptr;
  std::filesystem::rename(temporary_, file_);
  closed_ = true;
}

}  // namespace mvf
