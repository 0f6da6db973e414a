#pragma once

#include <filesystem>
#include <optional>

#include <opencv2/core.hpp>

namespace mvf {

// Reads a colour image as CV_8UC3 (BGR). Throws std::runtime_error naming the path when the file
// is missing, corrupt or not an image.
cv::Mat ReadColorImage(const std::filesystem::path& path);

// Reads an image as 8-bit grey (CV_8U), a mask's way. Throws as ReadColorImage does.
cv::Mat ReadGreyImage(const std::filesystem::path& path);

// The width and height a PNG or JPEG file states in its header, read without decoding the image
// (OpenCV 4.6 has no such query: imread decodes a 20000x20000 image whole before its size can be
// checked), so that a wrong or oversized image is refused in microseconds. nullopt for other
// formats and for files whose header is not that of a PNG or a baseline/progressive JPEG.
std::optional<cv::Size> ReadImageHeaderSize(const std::filesystem::path& path);

// z-depth in metres (CV_32F, 0 = none) as the 16-bit millimetres of depth PNGs: rounded, and
// clamped to [0, 65535].
cv::Mat DepthToMillimetres(const cv::Mat& depth_m);
// The inverse: 16-bit millimetres (CV_16U) as z-depth in metres (CV_32F, 0 = none).
cv::Mat MillimetresToDepth(const cv::Mat& depth_mm);

// Reads a 16-bit single-channel depth image (CV_16U, millimetres). Throws std::runtime_error
// naming the path when the file is missing, corrupt or of another type.
cv::Mat ReadDepthImage(const std::filesystem::path& path);

// Writes an image atomically; the format follows the extension (.png: 8 or 16 bit; .jpg).
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace mvf
