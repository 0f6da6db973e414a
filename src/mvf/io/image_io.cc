#include "mvf/io/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/util/check.h"

namespace mvf {

namespace {

// Decodes `path` with `flags`; `what` names the kind of image in the error.
cv::Mat DecodeImageFile(const std::filesystem::path& path, int flags, const char* what) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() + ": " + what + " not found");
  }
  const cv::Mat image = cv::imread(path.string(), flags);
  if (image.empty()) {
    throw std::runtime_error(path.string() + ": cannot decode image (corrupt or unsupported format)");
  }
  return image;
}

// Big-endian unsigned integer of `bytes` bytes at `data`.
std::uint32_t BigEndian(const unsigned char* data, int bytes) {
  std::uint32_t value = 0;
  for (int k = 0; k < bytes; ++k) value = (value << 8) | data[k];
  return value;
}

}  // namespace

std::optional<cv::Size> ReadImageHeaderSize(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  unsigned char head[24];
  if (!file.read(reinterpret_cast<char*>(head), sizeof(head))) return std::nullopt;
  // PNG: the 8-byte signature, then the IHDR chunk (length, "IHDR", width, height).
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::equal(kPng, kPng + 8, head)) {
    if (!std::equal(head + 12, head + 16, "IHDR")) return std::nullopt;
    return cv::Size(static_cast<int>(BigEndian(head + 16, 4)), static_cast<int>(BigEndian(head + 20, 4)));
  }
  // JPEG: SOI, then marker segments up to the first start of frame (SOF0-SOF15 but DHT C4, JPG
  // C8 and DAC CC), whose payload is precision, height, width.
  if (head[0] != 0xff || head[1] != 0xd8) return std::nullopt;
  file.seekg(2);
  for (int segments = 0; segments < 1000; ++segments) {
    unsigned char marker[4];
    if (!file.read(reinterpret_cast<char*>(marker), 2) || marker[0] != 0xff) return std::nullopt;
    while (marker[1] == 0xff) {  // fill bytes
      if (!file.read(reinterpret_cast<char*>(marker + 1), 1)) return std::nullopt;
    }
    const unsigned char type = marker[1];
    if (type == 0xd8 || type == 0x01 || (type >= 0xd0 && type <= 0xd7)) continue;  // no payload
    if (type == 0xd9 || type == 0xda) return std::nullopt;  // end of image or scan before a frame
    if (!file.read(reinterpret_cast<char*>(marker + 2), 2)) return std::nullopt;
    const std::uint32_t length = BigEndian(marker + 2, 2);
    if (length < 2) return std::nullopt;
    if (type >= 0xc0 && type <= 0xcf && type != 0xc4 && type != 0xc8 && type != 0xcc) {
      unsigned char frame[5];
      if (length < 7 || !file.read(reinterpret_cast<char*>(frame), 5)) return std::nullopt;
      return cv::Size(static_cast<int>(BigEndian(frame + 3, 2)), static_cast<int>(BigEndian(frame + 1, 2)));
    }
    file.seekg(length - 2, std::ios::cur);
  }
  return std::nullopt;
}

cv::Mat ReadColorImage(const std::filesystem::path& path) { return DecodeImageFile(path, cv::IMREAD_COLOR, "image"); }

cv::Mat ReadGreyImage(const std::filesystem::path& path) { return DecodeImageFile(path, cv::IMREAD_GRAYSCALE, "image"); }

cv::Mat ReadDepthImage(const std::filesystem::path& path) {
  const cv::Mat image = DecodeImageFile(path, cv::IMREAD_UNCHANGED, "depth image");
  if (image.type() != CV_16U) {
    throw std::runtime_error(path.string() + ": a depth image must be 16-bit single-channel (millimetres)");
  }
  return image;
}

cv::Mat MillimetresToDepth(const cv::Mat& depth_mm) {
  THROW_CHECK(depth_mm.type() == CV_16U);
  cv::Mat depth;
  depth_mm.convertTo(depth, CV_32F, 0.001);
  return depth;
}

cv::Mat DepthToMillimetres(const cv::Mat& depth_m) {
  cv::Mat millimetres(depth_m.size(), CV_16U);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* d = depth_m.ptr<float>(r);
    std::uint16_t* m = millimetres.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      m[c] = static_cast<std::uint16_t>(std::clamp(std::lround(d[c] * 1000.0f), 0L, 65535L));
    }
  }
  return millimetres;
}

void WriteImage(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  std::vector<int> parameters;
  const std::string extension = path.extension().string();
  if (extension == ".png") parameters = {cv::IMWRITE_PNG_COMPRESSION, 1};
  if (!cv::imencode(extension, image, bytes, parameters)) {
    throw std::runtime_error(path.string() + ": cannot encode image");
  }
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace mvf
