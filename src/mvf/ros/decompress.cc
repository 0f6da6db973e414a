#include "mvf/ros/decompress.h"

#include <fstream>
#include <stdexcept>
#include <vector>

#include <bzlib.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

namespace mvf {
namespace {

// A size from a file header is checked against what it may cost before it is allocated.
constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 30;

void CheckSize(std::size_t size, const std::string& context) {
  if (size > kMaxChunkBytes) throw std::runtime_error(context + ": uncompressed size " + std::to_string(size) + " bytes exceeds 1 GiB");
}

}  // namespace

ByteBuffer DecompressLz4Frame(std::span<const std::uint8_t> data, std::size_t size, const std::string& context) {
  CheckSize(size, context);
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) {
    throw std::runtime_error(context + ": cannot create an lz4 context");
  }
  ByteBuffer out(size);
  std::size_t in_used = 0, out_used = 0;
  std::size_t status = 1;
  while (status != 0 && in_used < data.size()) {
    std::size_t in_size = data.size() - in_used, out_size = size - out_used;
    status = LZ4F_decompress(dctx, out.data() + out_used, &out_size, data.data() + in_used, &in_size, nullptr);
    if (LZ4F_isError(status)) {
      const std::string name = LZ4F_getErrorName(status);
      LZ4F_freeDecompressionContext(dctx);
      throw std::runtime_error(context + ": lz4: " + name);
    }
    in_used += in_size;
    out_used += out_size;
    if (in_size == 0 && out_size == 0) break;
  }
  LZ4F_freeDecompressionContext(dctx);
  if (status != 0) throw std::runtime_error(context + ": lz4: the frame ends early");
  if (out_used != size) {
    throw std::runtime_error(context + ": lz4: " + std::to_string(out_used) + " bytes, the header says " + std::to_string(size));
  }
  return out;
}

ByteBuffer DecompressZstd(std::span<const std::uint8_t> data, std::size_t size, const std::string& context) {
  CheckSize(size, context);
  ByteBuffer out(size);
  const std::size_t result = ZSTD_decompress(out.data(), size, data.data(), data.size());
  if (ZSTD_isError(result)) throw std::runtime_error(context + ": zstd: " + ZSTD_getErrorName(result));
  if (result != size) {
    throw std::runtime_error(context + ": zstd: " + std::to_string(result) + " bytes, the header says " + std::to_string(size));
  }
  return out;
}

ByteBuffer DecompressZstdFrame(std::span<const std::uint8_t> data, const std::string& context) {
  const unsigned long long size = ZSTD_getFrameContentSize(data.data(), data.size());
  if (size == ZSTD_CONTENTSIZE_ERROR) throw std::runtime_error(context + ": zstd: not a zstd frame");
  if (size == ZSTD_CONTENTSIZE_UNKNOWN) throw std::runtime_error(context + ": zstd: the frame does not state its size");
  return DecompressZstd(data, static_cast<std::size_t>(size), context);
}

void DecompressZstdFile(const std::filesystem::path& in, const std::filesystem::path& out) {
  std::ifstream input(in, std::ios::binary);
  std::ofstream output(out, std::ios::binary | std::ios::trunc);
  if (!input) throw std::runtime_error(in.string() + ": cannot be read");
  if (!output) throw std::runtime_error(out.string() + ": cannot be written");
  std::unique_ptr<ZSTD_DCtx, std::size_t (*)(ZSTD_DCtx*)> context(ZSTD_createDCtx(), ZSTD_freeDCtx);
  std::vector<char> in_buffer(ZSTD_DStreamInSize()), out_buffer(ZSTD_DStreamOutSize());
  std::size_t last = 0;
  while (input) {
    input.read(in_buffer.data(), static_cast<std::streamsize>(in_buffer.size()));
    ZSTD_inBuffer chunk{in_buffer.data(), static_cast<std::size_t>(input.gcount()), 0};
    while (chunk.pos < chunk.size) {
      ZSTD_outBuffer produced{out_buffer.data(), out_buffer.size(), 0};
      last = ZSTD_decompressStream(context.get(), &produced, &chunk);
      if (ZSTD_isError(last)) throw std::runtime_error(in.string() + ": zstd: " + ZSTD_getErrorName(last));
      output.write(out_buffer.data(), static_cast<std::streamsize>(produced.pos));
    }
  }
  if (last != 0) throw std::runtime_error(in.string() + ": zstd: the file ends inside a frame (truncated)");
  if (!output) throw std::runtime_error(out.string() + ": write failed");
}

ByteBuffer DecompressBz2(std::span<const std::uint8_t> data, std::size_t size, const std::string& context) {
  CheckSize(size, context);
  ByteBuffer out(size);
  unsigned int out_size = static_cast<unsigned int>(size);
  // libbz2 takes non-const input pointers but does not write through them.
  const int result = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &out_size,
                                                const_cast<char*>(reinterpret_cast<const char*>(data.data())),
                                                static_cast<unsigned int>(data.size()), 0, 0);
  if (result != BZ_OK) throw std::runtime_error(context + ": bz2: error " + std::to_string(result) + " (corrupt chunk)");
  if (out_size != size) {
    throw std::runtime_error(context + ": bz2: " + std::to_string(out_size) + " bytes, the header says " + std::to_string(size));
  }
  return out;
}

std::uint32_t Crc32(std::span<const std::uint8_t> data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes the length as uInt: feed it in pieces below 4 GiB.
  for (std::size_t start = 0; start < data.size(); start += 1u << 30) {
    const std::size_t length = std::min<std::size_t>(data.size() - start, 1u << 30);
    crc = crc32(crc, data.data() + start, static_cast<uInt>(length));
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace mvf
