#include "mvf/shapes/primitive_segmentation.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mvf/shapes/region_growing.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

std::string_view PrimitiveClassName(PrimitiveClass label) {
  switch (label) {
    case PrimitiveClass::kSemisphere: return "semisphere";
    case PrimitiveClass::kCuboid: return "cuboid";
    case PrimitiveClass::kCylinder: return "cylinder";
    case PrimitiveClass::kRing: return "ring";
    case PrimitiveClass::kStick: return "stick";
    case PrimitiveClass::kSphere: return "sphere";
  }
  return "unknown";
}

std::optional<Primitive::Type> FittedType(PrimitiveClass label) {
  if (label == PrimitiveClass::kCuboid) return Primitive::Type::kCuboid;
  if (label == PrimitiveClass::kCylinder || label == PrimitiveClass::kStick) return Primitive::Type::kCylinder;
  return std::nullopt;
}

MVF_DEFINE_OPTIONS_JSON(GeometricSegmenterOptions, min_height_m, max_height_m, surface, concave_step_px, concave_threshold, max_height_step_m, min_region_share, max_fit_points, fit)

bool GeometricSegmenterOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("min_height_m", min_height_m, 0)
      .Greater("max_height_m", max_height_m, min_height_m)
      .Part("surface", surface)
      .InRange("concave_step_px", concave_step_px, 1, 10)
      .Greater("concave_threshold", concave_threshold, 0)
      .Greater("max_height_step_m", max_height_step_m, 0)
      .InClosedOpen("min_region_share", min_region_share, 0.0, 1.0)
      .AtLeast("max_fit_points", max_fit_points, 20)
      .Part("fit", fit);
}

MVF_DEFINE_OPTIONS_JSON(ViewSurfaceOptions, normal_step_px, max_relative_step, border_px)

bool ViewSurfaceOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("normal_step_px", normal_step_px, 1, 10)
      .Greater("max_relative_step", max_relative_step, 0)
      .InRange("border_px", border_px, 0, 5);
}

cv::Mat MaskInterior(const cv::Mat& mask, int border_px) {
  if (border_px == 0) return mask;
  cv::Mat interior;
  cv::erode(mask, interior, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * border_px + 1, 2 * border_px + 1)),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return interior;
}

ViewSurface ComputeViewSurface(const VirtualView& view, const ViewSurfaceOptions& options) {
  const int step = options.normal_step_px;
  const double max_relative_step = options.max_relative_step;
  const int w = view.depth.cols, h = view.depth.rows;
  ViewSurface surface{cv::Mat(h, w, CV_32FC3, cv::Scalar::all(0)), cv::Mat(h, w, CV_32FC3, cv::Scalar::all(0))};
  const Camera& c = view.camera;
  cv::Mat local(h, w, CV_32FC3, cv::Scalar::all(0));  // camera frame
  for (int v = 0; v < h; ++v) {
    const float* z = view.depth.ptr<float>(v);
    cv::Vec3f* p = local.ptr<cv::Vec3f>(v);
    for (int u = 0; u < w; ++u) {
      if (z[u] > 0) p[u] = cv::Vec3f(static_cast<float>((u - c.cx) / c.fx * z[u]), static_cast<float>((v - c.cy) / c.fy * z[u]), z[u]);
    }
  }
  const Eigen::Matrix3f rotation = view.world_from_camera.RotationMatrix().cast<float>();
  const Eigen::Vector3f translation = view.world_from_camera.translation.cast<float>();
  auto usable = [&](int u, int v, float z0) {
    if (u < 0 || v < 0 || u >= w || v >= h) return false;
    const float z = view.depth.at<float>(v, u);
    return z > 0 && std::abs(z - z0) <= max_relative_step * z0 * step;
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z0 = view.depth.at<float>(v, u);
      if (z0 <= 0) continue;
      const cv::Vec3f& p = local.at<cv::Vec3f>(v, u);
      const Eigen::Vector3f p_cam(p[0], p[1], p[2]);
      const Eigen::Vector3f p_world = rotation * p_cam + translation;
      surface.points.at<cv::Vec3f>(v, u) = cv::Vec3f(p_world.x(), p_world.y(), p_world.z());
      if (!usable(u - step, v, z0) || !usable(u + step, v, z0) || !usable(u, v - step, z0) || !usable(u, v + step, z0)) {
        continue;
      }
      const cv::Vec3f dx = local.at<cv::Vec3f>(v, u + step) - local.at<cv::Vec3f>(v, u - step);
      const cv::Vec3f dy = local.at<cv::Vec3f>(v + step, u) - local.at<cv::Vec3f>(v - step, u);
      Eigen::Vector3f n = Eigen::Vector3f(dx[0], dx[1], dx[2]).cross(Eigen::Vector3f(dy[0], dy[1], dy[2]));
      const float norm = n.norm();
      if (norm < 1e-12f) continue;
      n /= norm;
      if (n.dot(p_cam) > 0) n = -n;
      const Eigen::Vector3f n_world = rotation * n;
      surface.normals.at<cv::Vec3f>(v, u) = cv::Vec3f(n_world.x(), n_world.y(), n_world.z());
    }
  }
  return surface;
}

GeometricSegmenter::GeometricSegmenter(const GeometricSegmenterOptions& options) : options_(options) {
  THROW_CHECK_OPTIONS(options_);
}

std::vector<SegmentedInstance> GeometricSegmenter::Segment(const VirtualView& view, const ViewSurface& surface,
                                                           const TablePlane& table) const {
  const int w = view.depth.cols, h = view.depth.rows;
  auto point = [&](int i) {
    const cv::Vec3f& p = surface.points.ptr<cv::Vec3f>()[i];
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  auto normal = [&](int i) {
    const cv::Vec3f& n = surface.normals.ptr<cv::Vec3f>()[i];
    return Eigen::Vector3d(n[0], n[1], n[2]);
  };
  std::vector<char> foreground(static_cast<std::size_t>(w) * h, 0);
  std::vector<float> heights(static_cast<std::size_t>(w) * h, 0);
  std::vector<char> upward(static_cast<std::size_t>(w) * h, 0);
  const double cos_upward = std::cos(M_PI / 6);
  for (int i = 0; i < w * h; ++i) {
    if (view.depth.ptr<float>()[i] <= 0) continue;
    const Eigen::Vector3d p = point(i);
    const double height = table.Height(p);
    heights[i] = static_cast<float>(height);
    upward[i] = normal(i).dot(table.normal()) > cos_upward;
    foreground[i] = height > options_.min_height_m && height < options_.max_height_m && table.OverTable(p, 0.0);
  }
  // Concave creases (see the header).
  const int step = options_.concave_step_px;
  const double max_step = options_.surface.max_relative_step;
  std::vector<char> crease(static_cast<std::size_t>(w) * h, 0);
  for (int y = step; y < h - step; ++y) {
    for (int x = step; x < w - step; ++x) {
      const int i = y * w + x;
      if (!foreground[i]) continue;
      const float z0 = view.depth.ptr<float>()[i];
      for (const auto& [dx, dy] : {std::pair(1, 0), std::pair(0, 1), std::pair(1, 1), std::pair(1, -1)}) {
        const int a = (y - dy * step) * w + x - dx * step, b = (y + dy * step) * w + x + dx * step;
        if (upward[a] && upward[b] && std::abs(heights[a] - heights[b]) > options_.max_height_step_m) {
          crease[i] = 1;
          break;
        }
        const float za = view.depth.ptr<float>()[a];
        const float zb = view.depth.ptr<float>()[b];
        if (za <= 0 || zb <= 0 || std::abs(za - z0) > step * max_step * z0 || std::abs(zb - z0) > step * max_step * z0) {
          continue;
        }
        if ((1 / za + 1 / zb - 2 / z0) * z0 > options_.concave_threshold) {
          crease[i] = 1;
          break;
        }
      }
    }
  }
  // Regions grown from non-crease foreground pixels.
  std::vector<int> label;
  std::vector<std::vector<int>> regions = GrowRegions(
      w, h, [&](int i) { return foreground[i] && !crease[i]; },
      [&](int i, int j) {
        const float zi = view.depth.ptr<float>()[i], zj = view.depth.ptr<float>()[j];
        return std::abs(zi - zj) <= max_step * std::min(zi, zj);
      },
      &label);
  int neighbours[4];
  // Crease pixels join the neighbouring region nearest in depth, a ring per pass.
  for (int pass = 0; pass <= step; ++pass) {
    std::vector<std::pair<int, int>> joins;
    for (int i = 0; i < w * h; ++i) {
      if (!crease[i] || label[i] >= 0) continue;
      const float z = view.depth.ptr<float>()[i];
      float best = max_step * z;
      int best_label = -1;
      FourNeighbours(i, w, h, neighbours);
      for (int j : neighbours) {
        if (j < 0 || label[j] < 0) continue;
        const float dz = std::abs(view.depth.ptr<float>()[j] - z);
        if (dz <= best) {
          best = dz;
          best_label = label[j];
        }
      }
      if (best_label >= 0) joins.emplace_back(i, best_label);
    }
    if (joins.empty()) break;
    for (const auto& [i, id] : joins) {
      label[i] = id;
      regions[id].push_back(i);
    }
  }
  const int min_pixels = std::max(10, static_cast<int>(std::ceil(options_.min_region_share * w * h)));
  std::vector<SegmentedInstance> instances;
  const int max_points = options_.max_fit_points;
  for (const std::vector<int>& members : regions) {
    if (static_cast<int>(members.size()) < min_pixels) continue;
    cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
    for (int i : members) mask.ptr<uchar>()[i] = 255;
    const cv::Mat interior = MaskInterior(mask, options_.surface.border_px);
    std::vector<int> inside;
    for (int i : members) {
      if (interior.ptr<uchar>()[i] && !normal(i).isZero()) inside.push_back(i);
    }
    std::vector<Eigen::Vector3d> points, normals;
    const std::size_t stride = std::max<std::size_t>(1, inside.size() / max_points);
    for (std::size_t k = 0; k < inside.size(); k += stride) {
      points.push_back(point(inside[k]));
      normals.push_back(normal(inside[k]));
    }
    const std::optional<PrimitiveFit> cylinder = FitCylinder(points, normals, table, options_.fit);
    const std::optional<PrimitiveFit> cuboid = FitCuboid(points, normals, table, options_.fit);
    if (!cylinder && !cuboid) continue;
    SegmentedInstance instance;
    const bool is_cylinder = cylinder && (!cuboid || cylinder->inlier_ratio > cuboid->inlier_ratio);
    instance.label = is_cylinder ? PrimitiveClass::kCylinder : PrimitiveClass::kCuboid;
    instance.score = is_cylinder ? cylinder->inlier_ratio : cuboid->inlier_ratio;
    instance.mask = mask;
    instance.num_pixels = static_cast<int>(members.size());
    instances.push_back(std::move(instance));
  }
  return instances;
}

}  // namespace mvf
