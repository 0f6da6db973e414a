#include "mvf/io/image_io.h"

#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "mvf/io/atomic_file.h"

namespace mvf {

cv::Mat ReadColorImage(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() + ": image not found");
  }
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty()) {
    throw std::runtime_error(path.string() + ": cannot decode image (corrupt or unsupported format)");
  }
  return image;
}

cv::Mat ReadDepthImage(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() + ": depth image not found");
  }
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    throw std::runtime_error(path.string() + ": cannot decode image (corrupt or unsupported format)");
  }
  if (image.type() != CV_16U) {
    throw std::runtime_error(path.string() + ": a depth image must be 16-bit single-channel (millimetres)");
  }
  return image;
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
