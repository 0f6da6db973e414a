#include "mvf/eval/depth_errors.h"

#include <cmath>

#include "mvf/util/check.h"

namespace mvf {

void CompareDepthMaps(const cv::Mat& estimated_mm, const cv::Mat& true_mm, DepthMapErrors* errors) {
  THROW_CHECK(estimated_mm.type() == CV_16U && true_mm.type() == CV_16U && estimated_mm.size() == true_mm.size());
  for (int v = 0; v < true_mm.rows; ++v) {
    const std::uint16_t* e = estimated_mm.ptr<std::uint16_t>(v);
    const std::uint16_t* t = true_mm.ptr<std::uint16_t>(v);
    for (int u = 0; u < true_mm.cols; ++u) {
      if (t[u] == 0) continue;
      ++errors->true_pixels;
      if (e[u] != 0) errors->errors_m.push_back(std::abs(static_cast<double>(e[u]) - t[u]) / 1000.0);
    }
  }
}

PrimitiveDepthErrors DepthErrorsAgainstPrimitives(const cv::Mat& depth_mm, const cv::Mat& instance,
                                                  const Camera& camera, const Rigid3d& world_from_camera,
                                                  const std::vector<Primitive>& primitives,
                                                  const std::vector<int>& instance_ids, int stride) {
  THROW_CHECK(depth_mm.type() == CV_16U && instance.type() == CV_16U && depth_mm.size() == instance.size());
  THROW_CHECK(primitives.size() == instance_ids.size() && stride >= 1);
  PrimitiveDepthErrors result;
  for (int v = 0; v < depth_mm.rows; v += stride) {
    for (int u = 0; u < depth_mm.cols; u += stride) {
      const int id = instance.at<std::uint16_t>(v, u);
      for (std::size_t k = 0; k < primitives.size(); ++k) {
        if (instance_ids[k] != id) continue;
        // The ray (x, y, 1) in camera coordinates: its parameter at the hit is the z-depth.
        const Eigen::Vector3d direction = world_from_camera.rotation * camera.PixelToRay({u, v});
        const std::optional<double> z = primitives[k].IntersectRay(world_from_camera.translation, direction);
        if (!z) {
          ++result.misses;
        } else {
          result.errors_m.push_back(std::abs(depth_mm.at<std::uint16_t>(v, u) / 1000.0 - *z));
        }
      }
    }
  }
  return result;
}

}  // namespace mvf
