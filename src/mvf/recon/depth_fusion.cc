#include "mvf/recon/depth_fusion.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <tuple>

#include <open3d/geometry/PointCloud.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "mvf/geometry/cell_key.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

struct ViewGeometry {
  Eigen::Matrix3f k, k_inverse;
  Eigen::Matrix3f rotation;  // world_from_camera
  Eigen::Vector3f translation;
};

ViewGeometry MakeGeometry(const FusionView& view) {
  ViewGeometry g;
  g.k = view.camera.K().cast<float>();
  g.k_inverse = view.camera.K().inverse().cast<float>();
  g.rotation = view.world_from_camera.rotation.toRotationMatrix().cast<float>();
  g.translation = view.world_from_camera.translation.cast<float>();
  return g;
}

// Normal at pixel (x, y) of a depth map from its neighbours' back-projected points (one-sided
// where a neighbour is missing or across a depth step), camera frame, facing the camera.
Eigen::Vector3f DepthNormal(const cv::Mat& depth, const Eigen::Matrix3f& k_inverse, int x, int y,
                            const Eigen::Vector3f& centre) {
  auto point = [&](int px, int py) -> std::optional<Eigen::Vector3f> {
    if (px < 0 || py < 0 || px >= depth.cols || py >= depth.rows) return std::nullopt;
    const float d = depth.at<float>(py, px);
    if (d <= 0 || std::abs(d - centre.z()) > 0.02f * centre.z()) return std::nullopt;
    return d * (k_inverse * Eigen::Vector3f(px, py, 1));
  };
  auto difference = [&](int dx, int dy) -> std::optional<Eigen::Vector3f> {
    const auto plus = point(x + dx, y + dy), minus = point(x - dx, y - dy);
    if (plus && minus) return *plus - *minus;
    if (plus) return *plus - centre;
    if (minus) return centre - *minus;
    return std::nullopt;
  };
  const auto du = difference(1, 0), dv = difference(0, 1);
  Eigen::Vector3f normal = du && dv ? du->cross(*dv) : Eigen::Vector3f::Zero();
  if (normal.squaredNorm() < 1e-20f) normal = -centre;
  normal.normalize();
  return normal.dot(centre) > 0 ? -normal : normal;
}

// The points of all views averaged per voxel (points, colours and normals), on Open3D's grid:
// cells counted from the points' minimum corner less half a voxel. Open3D 0.16's VoxelDownSample
// does the same but hashes one point after the other into a map on one thread, and wants the
// points in its own cloud of doubles first; here the 64-bit cell keys are sorted in parallel and
// each run of equal keys is averaged.
PointCloud VoxelAverage(const std::vector<PointCloud>& clouds, double voxel) {
  std::vector<std::size_t> offsets(clouds.size() + 1, 0);
  for (std::size_t v = 0; v < clouds.size(); ++v) offsets[v + 1] = offsets[v] + clouds[v].size();
  Eigen::Vector3f low = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  for (const PointCloud& cloud : clouds) {
    for (const Eigen::Vector3f& p : cloud.points) low = low.cwiseMin(p);
  }
  const Eigen::Vector3d origin = low.cast<double>() - Eigen::Vector3d::Constant(voxel / 2);
  struct Entry {
    std::int64_t key;
    std::uint32_t view, index;
  };
  std::vector<Entry> entries(offsets.back());
  tbb::parallel_for(std::size_t{0}, clouds.size(), [&](std::size_t v) {
    for (std::size_t i = 0; i < clouds[v].size(); ++i) {
      const Eigen::Vector3i cell = ((clouds[v].points[i].cast<double>() - origin) / voxel).array().floor().cast<int>();
      THROW_CHECK_MSG((cell.array() < (1 << 21)).all(), << "fusion: the cloud spans more than 2^21 voxels");
      entries[offsets[v] + i] = {CellKey(cell), static_cast<std::uint32_t>(v), static_cast<std::uint32_t>(i)};
    }
  });
  tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  std::vector<std::size_t> starts;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    if (e == 0 || entries[e].key != entries[e - 1].key) starts.push_back(e);
  }
  starts.push_back(entries.size());
  const std::size_t cells = starts.size() - 1;
  PointCloud out;
  out.points.resize(cells);
  out.colors.resize(cells);
  out.normals.resize(cells);
  tbb::parallel_for(std::size_t{0}, cells, [&](std::size_t c) {
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), color = point, normal = point;
    for (std::size_t e = starts[c]; e < starts[c + 1]; ++e) {
      const PointCloud& cloud = clouds[entries[e].view];
      point += cloud.points[entries[e].index].cast<double>();
      color += cloud.colors[entries[e].index].cast<double>();
      normal += cloud.normals[entries[e].index].cast<double>();
    }
    const double count = static_cast<double>(starts[c + 1] - starts[c]);
    out.points[c] = (point / count).cast<float>();
    out.colors[c] = (color / count).cast<float>();
    out.normals[c] = (normal / count).cast<float>();
  });
  return out;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(FusionOptions, max_reprojection_px, max_relative_depth, min_consistent_views, max_free_space_violations, free_space_margin, weight_by_cost, cost_weight_offset, voxel_size_m, outlier_neighbours, outlier_std_ratio)

bool FusionOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("max_reprojection_px", max_reprojection_px, 0)
      .Greater("max_relative_depth", max_relative_depth, 0)
      .AtLeast("min_consistent_views", min_consistent_views, 0)
      .AtLeast("max_free_space_violations", max_free_space_violations, -1)
      .Greater("free_space_margin", free_space_margin, 0)
      .Greater("cost_weight_offset", cost_weight_offset, 0)
      .AtLeast("voxel_size_m", voxel_size_m, 0)
      .AtLeast("outlier_neighbours", outlier_neighbours, 0)
      .Greater("outlier_std_ratio", outlier_std_ratio, 0);
}

FusionResult FuseDepthMaps(const std::vector<FusionView>& views, const FusionOptions& options) {
  THROW_CHECK_OPTIONS(options);
  std::vector<ViewGeometry> geometry;
  for (const FusionView& view : views) {
    THROW_CHECK(!view.camera.HasDistortion() && view.depth.type() == CV_32F && view.color.type() == CV_8UC3 &&
                view.depth.cols == view.camera.width && view.depth.rows == view.camera.height &&
                view.color.size() == view.depth.size());
    for (int n : view.neighbours) THROW_CHECK(n >= 0 && n < static_cast<int>(views.size()));
    THROW_CHECK(view.cost.empty() || (view.cost.type() == CV_32F && view.cost.size() == view.depth.size()));
    geometry.push_back(MakeGeometry(view));
  }

  std::vector<PointCloud> per_view(views.size());
  FusionResult result;
  result.fused_depth.resize(views.size());
  const float max_reprojection_sq = static_cast<float>(options.max_reprojection_px * options.max_reprojection_px);
  const float max_relative_depth = static_cast<float>(options.max_relative_depth);
  const float free_space_factor = static_cast<float>(1.0 + options.free_space_margin);
  const float cost_offset = static_cast<float>(options.cost_weight_offset);
  // The weight of a view's depth at pixel (x, y) in the fused mean.
  auto weight = [&](const FusionView& view, int x, int y) {
    return options.weight_by_cost && !view.cost.empty() ? 1.0f / (view.cost.at<float>(y, x) + cost_offset) : 1.0f;
  };
  tbb::parallel_for(std::size_t{0}, views.size(), [&](std::size_t r) {
    const FusionView& view = views[r];
    const ViewGeometry& g = geometry[r];
    cv::Mat fused = cv::Mat::zeros(view.depth.size(), CV_32F);
    // Per neighbour, with R, t its camera from the reference's and K_n its intrinsics, the products
    // the loop below needs, formed once: a reference camera point x lands at the neighbour's
    // homogeneous pixel K_n (R x + t) (whose third coordinate is its depth there, K_n's last row
    // being (0, 0, 1)), and the neighbour's pixel (u, v) at depth z back at z R^T K_n^-1 (u, v, 1)
    // - R^T t in the reference camera.
    struct Link {
      const FusionView* view;
      Eigen::Matrix3f to_pixel;  // K_n R
      Eigen::Vector3f to_pixel_offset;  // K_n t
      Eigen::Matrix3f from_pixel;  // R^T K_n^-1
      Eigen::Vector3f from_pixel_offset;  // R^T t
    };
    std::vector<Link> links;
    for (int n : view.neighbours) {
      if (n == static_cast<int>(r)) continue;
      const Rigid3d relative = views[n].world_from_camera.Inverse() * view.world_from_camera;
      const Eigen::Matrix3f rotation = relative.rotation.toRotationMatrix().cast<float>();
      const Eigen::Vector3f translation = relative.translation.cast<float>();
      links.push_back({&views[n], geometry[n].k * rotation, geometry[n].k * translation,
                       rotation.transpose() * geometry[n].k_inverse, rotation.transpose() * translation});
    }
    PointCloud& out = per_view[r];
    for (int y = 0; y < view.depth.rows; ++y) {
      const float* depth_row = view.depth.ptr<float>(y);
      for (int x = 0; x < view.depth.cols; ++x) {
        const float d = depth_row[x];
        if (d <= 0) continue;
        const Eigen::Vector3f point = d * (g.k_inverse * Eigen::Vector3f(x, y, 1));
        const float own_weight = weight(view, x, y);
        Eigen::Vector3f sum = own_weight * point;
        float weights = own_weight;
        int agreeing = 0, violations = 0;
        for (const Link& link : links) {
          const Eigen::Vector3f projected = link.to_pixel * point + link.to_pixel_offset;
          if (projected.z() <= 0) continue;
          const float pu = projected.x() / projected.z(), pv = projected.y() / projected.z();
          // Rounded to the nearest pixel as std::lround does, the image's bounds tested first.
          if (!(pu > -0.5f && pv > -0.5f && pu < link.view->depth.cols - 0.5f && pv < link.view->depth.rows - 0.5f)) {
            continue;
          }
          const int u = static_cast<int>(pu + 0.5f), v = static_cast<int>(pv + 0.5f);
          const float neighbour_depth = link.view->depth.ptr<float>(v)[u];
          if (neighbour_depth <= 0) continue;
          // The neighbour's point, back in the reference frame.
          const Eigen::Vector3f back =
              neighbour_depth * (link.from_pixel * Eigen::Vector3f(u, v, 1)) - link.from_pixel_offset;
          if (back.z() <= 0) continue;
          const Eigen::Vector3f reprojected = g.k * back;
          const float ex = reprojected.x() / reprojected.z() - x, ey = reprojected.y() / reprojected.z() - y;
          if (ex * ex + ey * ey > max_reprojection_sq || std::abs(back.z() - d) > max_relative_depth * d) {
            violations += neighbour_depth > projected.z() * free_space_factor;
            continue;
          }
          const float neighbour_weight = weight(*link.view, u, v);
          sum += neighbour_weight * back;
          weights += neighbour_weight;
          ++agreeing;
        }
        if (options.min_consistent_views > 0) {
          if (agreeing < options.min_consistent_views) continue;
          if (options.max_free_space_violations >= 0 && violations > options.max_free_space_violations) continue;
        }
        const Eigen::Vector3f mean = sum / weights;
        fused.at<float>(y, x) = mean.z();
        out.points.push_back(g.rotation * mean + g.translation);
        const cv::Vec3b bgr = view.color.at<cv::Vec3b>(y, x);
        out.colors.emplace_back(bgr[2] / 255.0f, bgr[1] / 255.0f, bgr[0] / 255.0f);
        out.normals.push_back(g.rotation * DepthNormal(view.depth, g.k_inverse, x, y, point));
      }
    }
    result.fused_depth[r] = fused;
  });

  for (const PointCloud& cloud : per_view) result.num_consistent_pixels += cloud.size();
  PointCloud cloud;
  if (options.voxel_size_m > 0 && result.num_consistent_pixels > 0) {
    cloud = VoxelAverage(per_view, options.voxel_size_m);
  } else {
    for (const PointCloud& v : per_view) {
      cloud.points.insert(cloud.points.end(), v.points.begin(), v.points.end());
      cloud.colors.insert(cloud.colors.end(), v.colors.begin(), v.colors.end());
      cloud.normals.insert(cloud.normals.end(), v.normals.begin(), v.normals.end());
    }
  }
  per_view.clear();
  if (options.outlier_neighbours > 0 && cloud.size() > static_cast<std::size_t>(options.outlier_neighbours)) {
    open3d::geometry::PointCloud positions;
    positions.points_.reserve(cloud.size());
    for (const Eigen::Vector3f& p : cloud.points) positions.points_.push_back(p.cast<double>());
    const std::vector<std::size_t> kept =
        std::get<1>(positions.RemoveStatisticalOutliers(options.outlier_neighbours, options.outlier_std_ratio));
    for (std::size_t k = 0; k < kept.size(); ++k) {
      cloud.points[k] = cloud.points[kept[k]];
      cloud.colors[k] = cloud.colors[kept[k]];
      cloud.normals[k] = cloud.normals[kept[k]];
    }
    cloud.points.resize(kept.size());
    cloud.colors.resize(kept.size());
    cloud.normals.resize(kept.size());
  }
  for (Eigen::Vector3f& n : cloud.normals) n.normalize();
  result.cloud = std::move(cloud);
  return result;
}

}  // namespace mvf
