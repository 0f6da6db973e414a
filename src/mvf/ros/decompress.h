// The block codecs of bag chunks, each a thin wrapper over its Debian library (liblz4's frame
// format, libzstd, libbz2) that checks the size it was promised.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace mvf {

// Decompressed bytes. Not zero-filled first: a size a corrupt header claims costs memory only
// as far as the codec really writes.
class ByteBuffer {
 public:
  ByteBuffer() = default;
  explicit ByteBuffer(std::size_t size) : data_(new std::uint8_t[size]), size_(size) {}
  std::uint8_t* data() { return data_.get(); }
  std::span<const std::uint8_t> bytes() const { return {data_.get(), size_}; }

 private:
  std::unique_ptr<std::uint8_t[]> data_;
  std::size_t size_ = 0;
};

// Each throws std::runtime_error "CONTEXT: PROBLEM" when the data is corrupt, does not
// decompress to exactly `size` bytes, or `size` exceeds 1 GiB (no recorder writes such chunks).
ByteBuffer DecompressLz4Frame(std::span<const std::uint8_t> data, std::size_t size, const std::string& context);
ByteBuffer DecompressZstd(std::span<const std::uint8_t> data, std::size_t size, const std::string& context);
ByteBuffer DecompressBz2(std::span<const std::uint8_t> data, std::size_t size, const std::string& context);

// A zstd frame whose header states its size (rosbag2's per-message compression).
ByteBuffer DecompressZstdFrame(std::span<const std::uint8_t> data, const std::string& context);
// The zstd file `in` decompressed into the file `out`, streaming (rosbag2's per-file compression
// writes frames without their size). Throws std::runtime_error naming `in`.
void DecompressZstdFile(const std::filesystem::path& in, const std::filesystem::path& out);

// CRC-32 (ISO-HDLC, as zlib and MCAP compute it).
std::uint32_t Crc32(std::span<const std::uint8_t> data);

}  // namespace mvf
