#include "mvf/io/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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

}  // namespace

cv::Mat ReadColorImage(const std::filesystem::path& path) { return DecodeImageFile(path, cv::IMREAD_COLOR, "image"); }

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
