#include "mvf/report/html.h"

#include <algorithm>
#include <vector>

namespace mvf {

Eigen::Vector3f PrimitiveColour(Primitive::Type type) {
  return type == Primitive::Type::kCuboid ? Eigen::Vector3f(0.95f, 0.55f, 0.1f) : Eigen::Vector3f(0.2f, 0.5f, 0.95f);
}

// A few lines, so no library for it.
std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::size_t size = bytes.size();
  const auto byte = [&](std::size_t i) { return i < size ? static_cast<unsigned>(static_cast<unsigned char>(bytes[i])) : 0u; };
  std::string text;
  text.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned value = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    text += kAlphabet[(value >> 18) & 63];
    text += kAlphabet[(value >> 12) & 63];
    text += i + 1 < size ? kAlphabet[(value >> 6) & 63] : '=';
    text += i + 2 < size ? kAlphabet[value & 63] : '=';
  }
  return text;
}

Eigen::AlignedBox3f BulkBounds(const PointCloud& cloud) {
  Eigen::AlignedBox3f box;
  if (cloud.points.empty()) return box;
  std::vector<float> values(cloud.points.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = cloud.points[i][axis];
    const std::size_t lo = values.size() / 50, hi = values.size() - 1 - values.size() / 50;
    std::nth_element(values.begin(), values.begin() + lo, values.end());
    box.min()[axis] = values[lo];
    std::nth_element(values.begin(), values.begin() + hi, values.end());
    box.max()[axis] = values[hi];
  }
  return box;
}

Eigen::AlignedBox3f SceneFocus(const PointCloud& cloud, const Eigen::AlignedBox3f& solids) {
  if (solids.isEmpty()) return BulkBounds(cloud);
  const Eigen::Vector3f margin = 0.5f * solids.sizes();
  return Eigen::AlignedBox3f(solids.min() - margin, solids.max() + margin);
}

}  // namespace mvf
