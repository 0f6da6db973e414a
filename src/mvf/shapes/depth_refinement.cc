#include "mvf/shapes/depth_refinement.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include "mvf/shapes/region_growing.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(DepthRefinementOptions, table, table_band_m, object_height_m, bottom_radius_m, below_table_m, table_margin_m, max_object_height_m, denoise_radius_m, denoise_min_neighbours, normal_radius_m,
                        free_space_views, free_space_tolerance, max_free_space_share, image_scale, max_views, splat_radius_m, refine, connectivity_relative_depth, min_region_share, temporal_radius, temporal_relative_depth, median_radius_px, fill_table)

bool DepthRefinementOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("table", table)
      .Greater("table_band_m", table_band_m, 0)
      .AtLeast("object_height_m", object_height_m, table_band_m)
      .AtLeast("bottom_radius_m", bottom_radius_m, 0)
      .AtLeast("below_table_m", below_table_m, 0)
      .AtLeast("table_margin_m", table_margin_m, 0)
      .Greater("max_object_height_m", max_object_height_m, object_height_m)
      .Greater("denoise_radius_m", denoise_radius_m, 0)
      .AtLeast("denoise_min_neighbours", denoise_min_neighbours, 0)
      .AtLeast("normal_radius_m", normal_radius_m, 0.0)
      .AtLeast("free_space_views", free_space_views, 0)
      .Greater("free_space_tolerance", free_space_tolerance, 0)
      .InOpenClosed("max_free_space_share", max_free_space_share, 0.0, 1.0)
      .InOpenClosed("image_scale", image_scale, 0.0, 1.0)
      .AtLeast("max_views", max_views, 1)
      .Greater("splat_radius_m", splat_radius_m, 0)
      .Greater("connectivity_relative_depth", connectivity_relative_depth, 0)
      .Greater("temporal_relative_depth", temporal_relative_depth, 0)
      .InClosedOpen("min_region_share", min_region_share, 0.0, 1.0)
      .AtLeast("temporal_radius", temporal_radius, 0)
      .AtLeast("median_radius_px", median_radius_px, 0);
}

std::string DepthRefinementResult::BriefReport() const {
  std::ostringstream text;
  if (!table) return "no table plane found";
  text << "table " << num_table_points << " points, objects " << num_object_points << " points (" << num_dropped_points
       << " dropped, " << num_free_space_points << " of them by the free-space test), " << views.size() << " virtual views in " << seconds << " s";
  return text.str();
}

cv::Mat ProjectPoints(const std::vector<Eigen::Vector3f>& points, const Camera& camera, const Rigid3d& world_from_camera,
                      double splat_radius_m) {
  cv::Mat depth(camera.height, camera.width, CV_32F, cv::Scalar(0));
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Matrix3f rotation = camera_from_world.RotationMatrix().cast<float>();
  const Eigen::Vector3f translation = camera_from_world.translation.cast<float>();
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const float splat = static_cast<float>(splat_radius_m) * fx;
  for (const Eigen::Vector3f& p_in_world : points) {
    const Eigen::Vector3f p = rotation * p_in_world + translation;
    if (p.z() <= 1e-4f) continue;
    const int r = std::clamp(static_cast<int>(std::lround(splat / p.z())), 1, 5);
    const int u = static_cast<int>(std::lround(fx * p.x() / p.z() + cx));
    const int v = static_cast<int>(std::lround(fy * p.y() / p.z() + cy));
    if (u < -r || v < -r || u >= camera.width + r || v >= camera.height + r) continue;
    for (int y = std::max(0, v - r); y <= std::min(camera.height - 1, v + r); ++y) {
      float* row = depth.ptr<float>(y);
      for (int x = std::max(0, u - r); x <= std::min(camera.width - 1, u + r); ++x) {
        if (row[x] == 0 || p.z() < row[x]) row[x] = p.z();
      }
    }
  }
  return depth;
}

namespace {

Camera VirtualCamera(const Camera& camera, double scale) {
  Camera out;
  out.width = std::max(1, static_cast<int>(std::lround(camera.width * scale)));
  out.height = std::max(1, static_cast<int>(std::lround(camera.height * scale)));
  // Pixel centres at integers: x_out = (x_in + 0.5) * s - 0.5.
  const double sx = static_cast<double>(out.width) / camera.width, sy = static_cast<double>(out.height) / camera.height;
  out.fx = camera.fx * sx;
  out.fy = camera.fy * sy;
  out.cx = (camera.cx + 0.5) * sx - 0.5;
  out.cy = (camera.cy + 0.5) * sy - 0.5;
  return out;
}

// Keeps the points that Level 1's depth maps do not see through (see the header).
std::vector<char> FreeSpaceTest(const std::vector<Eigen::Vector3d>& points, const std::vector<Camera>& cameras,
                                const std::vector<Rigid3d>& world_from_camera, const std::vector<FusedDepthMap>& depth_maps,
                                const DepthRefinementOptions& options) {
  std::vector<char> keep(points.size(), 1);
  if (depth_maps.empty() || options.free_space_views == 0) return keep;
  const int count = std::min<int>(options.free_space_views, static_cast<int>(depth_maps.size()));
  std::vector<const FusedDepthMap*> used;
  for (int k = 0; k < count; ++k) {
    used.push_back(&depth_maps[count == 1 ? 0 : k * (depth_maps.size() - 1) / (count - 1)]);
  }
  std::vector<Rigid3d> camera_from_world;
  for (const FusedDepthMap* map : used) camera_from_world.push_back(world_from_camera[map->frame].Inverse());
  const double tolerance = options.free_space_tolerance;
  tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t i) {
    int confirmed = 0, seen_through = 0;
    for (std::size_t k = 0; k < used.size(); ++k) {
      const Eigen::Vector3d p = camera_from_world[k] * points[i];
      if (p.z() <= 0) continue;
      const Camera& camera = cameras[used[k]->frame];
      const Eigen::Vector2d pixel = camera.Project(p);
      if (!camera.InImage(pixel)) continue;
      // The nearest surface around the pixel: a point on a silhouette (a limb of a curved object)
      // is seen through only when the whole 3x3 neighbourhood lies behind it.
      const int u = static_cast<int>(std::lround(pixel.x())), v = static_cast<int>(std::lround(pixel.y()));
      float d = 0;
      for (int y = std::max(0, v - 1); y <= std::min(camera.height - 1, v + 1); ++y) {
        for (int x = std::max(0, u - 1); x <= std::min(camera.width - 1, u + 1); ++x) {
          const float z = used[k]->depth.at<float>(y, x);
          if (z > 0 && (d == 0 || z < d)) d = z;
        }
      }
      if (d <= 0) continue;
      if (d > p.z() * (1 + tolerance)) {
        ++seen_through;
      } else if (d >= p.z() * (1 - tolerance)) {
        ++confirmed;
      }
    }
    keep[i] = seen_through <= options.max_free_space_share * (confirmed + seen_through);
  });
  return keep;
}

// The indices where `mask` is set, in order.
std::vector<std::size_t> IndicesWhere(const std::vector<char>& mask) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i]) indices.push_back(i);
  }
  return indices;
}

// Double thresholding and denoising of the cloud against the table (see the header).
void ThresholdCloud(const PointCloud& cloud, const TablePlane& table, const std::vector<Camera>& cameras,
                    const std::vector<Rigid3d>& world_from_camera, const std::vector<FusedDepthMap>& depth_maps,
                    const DepthRefinementOptions& options, DepthRefinementResult* result) {
  std::vector<std::size_t> objects, uncertain;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const double h = table.Height(p);
    if (std::abs(h) < options.table_band_m) {
      ++result->num_table_points;
    } else if (h < -options.below_table_m || h > options.max_object_height_m ||
               !table.OverTable(p, options.table_margin_m)) {
      ++result->num_dropped_points;
    } else if (h > options.object_height_m) {
      objects.push_back(i);
    } else if (h > 0) {
      uncertain.push_back(i);
    } else {
      ++result->num_dropped_points;
    }
  }
  auto o3d = std::make_shared<open3d::geometry::PointCloud>();
  const bool normals = cloud.HasNormals(), colors = cloud.HasColors();
  auto add = [&](std::size_t i) {
    o3d->points_.push_back(cloud.points[i].cast<double>());
    if (normals) o3d->normals_.push_back(cloud.normals[i].cast<double>());
    if (colors) o3d->colors_.push_back(cloud.colors[i].cast<double>());
  };
  for (std::size_t i : objects) add(i);
  std::vector<char> keep_uncertain(uncertain.size(), 0);
  if (!objects.empty() && options.bottom_radius_m > 0) {
    const open3d::geometry::KDTreeFlann tree(*o3d);
    tbb::parallel_for(std::size_t{0}, uncertain.size(), [&](std::size_t k) {
      std::vector<int> index;
      std::vector<double> distance_sq;
      const Eigen::Vector3d query = cloud.points[uncertain[k]].cast<double>();
      keep_uncertain[k] = tree.SearchHybrid(query, options.bottom_radius_m, 1, index, distance_sq) > 0;
    });
  }
  for (std::size_t k = 0; k < uncertain.size(); ++k) {
    if (keep_uncertain[k]) {
      add(uncertain[k]);
    } else {
      ++result->num_table_points;
    }
  }
  const std::vector<char> visible = FreeSpaceTest(o3d->points_, cameras, world_from_camera, depth_maps, options);
  const std::vector<std::size_t> kept = IndicesWhere(visible);
  result->num_free_space_points = o3d->points_.size() - kept.size();
  result->num_dropped_points += result->num_free_space_points;
  o3d = o3d->SelectByIndex(kept);
  const std::size_t before = o3d->points_.size();
  if (options.denoise_min_neighbours > 0 && before > 0) {
    // Open3D's RemoveRadiusOutliers keeps a point with more than min_neighbours points (itself
    // among them) within the radius, and finds all of them, sorted: ~80 within 1 cm on a surface
    // sampled at 2 mm. The first min_neighbours + 1 by a bounded search tell the same (the same
    // strict radius): the same points kept, the stage 1.65 -> 1.08 s on the 60-frame e2e capture.
    const open3d::geometry::KDTreeFlann tree(*o3d);
    std::vector<char> dense(before, 0);
    tbb::parallel_for(std::size_t{0}, before, [&](std::size_t i) {
      std::vector<int> index;
      std::vector<double> distance_sq;
      dense[i] = tree.SearchHybrid(o3d->points_[i], options.denoise_radius_m, options.denoise_min_neighbours + 1, index,
                                   distance_sq) > options.denoise_min_neighbours;
    });
    o3d = o3d->SelectByIndex(IndicesWhere(dense));
  }
  result->num_dropped_points += before - o3d->points_.size();
  if (options.normal_radius_m > 0 && o3d->HasNormals()) {
    // Level 1's normals come from +-1 pixel differences of one depth map each, averaged per
    // voxel; a plane through the neighbours within normal_radius_m is steadier (Open3D),
    // turned to face the way Level 1's did.
    const std::vector<Eigen::Vector3d> fused = o3d->normals_;
    o3d->EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(options.normal_radius_m, 30));
    for (std::size_t i = 0; i < fused.size(); ++i) {
      if (o3d->normals_[i].dot(fused[i]) < 0) o3d->normals_[i] = -o3d->normals_[i];
    }
  }
  result->object_cloud.points.reserve(o3d->points_.size());
  for (const Eigen::Vector3d& p : o3d->points_) result->object_cloud.points.push_back(p.cast<float>());
  for (const Eigen::Vector3d& n : o3d->normals_) result->object_cloud.normals.push_back(n.cast<float>());
  for (const Eigen::Vector3d& c : o3d->colors_) result->object_cloud.colors.push_back(c.cast<float>());
  result->num_object_points = result->object_cloud.points.size();
}

// Drops 4-connected regions (neighbours within a relative depth step) smaller than min_pixels.
void RemoveSmallRegions(cv::Mat& depth, double relative_step, int min_pixels) {
  float* z = depth.ptr<float>();
  std::vector<int> label;
  const std::vector<std::vector<int>> regions = GrowRegions(
      depth.cols, depth.rows, [z](int i) { return z[i] != 0; },
      [z, relative_step](int i, int j) { return std::abs(z[j] - z[i]) <= relative_step * z[i]; }, &label);
  for (const std::vector<int>& region : regions) {
    if (static_cast<int>(region.size()) >= min_pixels) continue;
    for (int i : region) z[i] = 0;
  }
}

// The depth of `source` seen from `target` (nearest surface per pixel, no splat).
cv::Mat WarpDepth(const VirtualView& source, const cv::Mat& source_depth, const VirtualView& target) {
  cv::Mat warped(target.camera.height, target.camera.width, CV_32F, cv::Scalar(0));
  const Rigid3d target_from_source = target.world_from_camera.Inverse() * source.world_from_camera;
  const Eigen::Matrix3d rotation = target_from_source.RotationMatrix();
  const Camera& s = source.camera;
  const Camera& t = target.camera;
  for (int v = 0; v < source_depth.rows; ++v) {
    const float* row = source_depth.ptr<float>(v);
    for (int u = 0; u < source_depth.cols; ++u) {
      if (row[u] == 0) continue;
      const double z = row[u];
      const Eigen::Vector3d p =
          rotation * Eigen::Vector3d((u - s.cx) / s.fx * z, (v - s.cy) / s.fy * z, z) + target_from_source.translation;
      if (p.z() <= 1e-4) continue;
      const int x = static_cast<int>(std::lround(t.fx * p.x() / p.z() + t.cx));
      const int y = static_cast<int>(std::lround(t.fy * p.y() / p.z() + t.cy));
      if (x < 0 || y < 0 || x >= t.width || y >= t.height) continue;
      float& out = warped.at<float>(y, x);
      if (out == 0 || p.z() < out) out = static_cast<float>(p.z());
    }
  }
  return warped;
}

// Per pixel with a depth: the mean of its own value and the warped neighbours' values within a
// relative tolerance of it. Pixels without a depth stay empty.
cv::Mat TemporalAverage(const cv::Mat& own, const std::vector<cv::Mat>& warped, double relative_tolerance) {
  cv::Mat out = own.clone();
  for (int v = 0; v < own.rows; ++v) {
    const float* row = own.ptr<float>(v);
    float* out_row = out.ptr<float>(v);
    for (int u = 0; u < own.cols; ++u) {
      const float z = row[u];
      if (z == 0) continue;
      double sum = z;
      int count = 1;
      for (const cv::Mat& w : warped) {
        const float zw = w.ptr<float>(v)[u];
        if (zw != 0 && std::abs(zw - z) < relative_tolerance * z) {
          sum += zw;
          ++count;
        }
      }
      out_row[u] = static_cast<float>(sum / count);
    }
  }
  return out;
}

// Median over the valid pixels of each valid pixel's window. OpenCV's medianBlur would mix the
// empty pixels (0) into the median, eating the borders of every region.
cv::Mat MaskedMedian(const cv::Mat& depth, int radius) {
  cv::Mat out = depth.clone();
  std::vector<float> values;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      if (depth.at<float>(v, u) == 0) continue;
      values.clear();
      for (int y = std::max(0, v - radius); y <= std::min(depth.rows - 1, v + radius); ++y) {
        const float* row = depth.ptr<float>(y);
        for (int x = std::max(0, u - radius); x <= std::min(depth.cols - 1, u + radius); ++x) {
          if (row[x] != 0) values.push_back(row[x]);
        }
      }
      std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
      out.at<float>(v, u) = values[values.size() / 2];
    }
  }
  return out;
}

// Missing pixels whose ray meets the table (inside its hull) get the plane's z-depth.
void FillTable(const VirtualView& view, const TablePlane& table, double margin, cv::Mat& depth) {
  const Eigen::Vector3d n = table.normal();
  const Eigen::Vector3d centre = view.world_from_camera.translation;
  const Eigen::Matrix3d rotation = view.world_from_camera.RotationMatrix();
  const double centre_height = table.Height(centre);
  const Camera& c = view.camera;
  for (int v = 0; v < depth.rows; ++v) {
    float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (row[u] != 0) continue;
      // Ray with unit z in the camera: p(z) = centre + z * ray_in_world.
      const Eigen::Vector3d ray = rotation * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const double rate = n.dot(ray);
      if (rate >= -1e-9) continue;
      const double z = -centre_height / rate;
      if (z > 0 && table.OverTable(centre + z * ray, margin)) row[u] = static_cast<float>(z);
    }
  }
}

}  // namespace

DepthRefinementResult RefineDepth(const PointCloud& cloud, const std::vector<Camera>& cameras,
                                  const std::vector<Rigid3d>& world_from_camera,
                                  const std::vector<FusedDepthMap>& depth_maps, const DepthRefinementOptions& options,
                                  const std::optional<Eigen::Vector3d>& gravity) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(cameras.size() == world_from_camera.size() && !cameras.empty());
  Timer timer;
  DepthRefinementResult result;
  result.table = EstimateTablePlane(cloud, world_from_camera, options.table, gravity);
  if (!result.table) return result;
  const TablePlane& table = *result.table;
  for (const FusedDepthMap& map : depth_maps) {
    THROW_CHECK(map.frame >= 0 && map.frame < static_cast<int>(cameras.size()));
    THROW_CHECK(map.depth.type() == CV_32F && map.depth.cols == cameras[map.frame].width &&
                map.depth.rows == cameras[map.frame].height);
  }
  ThresholdCloud(cloud, table, cameras, world_from_camera, depth_maps, options, &result);

  const int num_frames = static_cast<int>(cameras.size());
  const int num_views = std::min(num_frames, options.max_views);
  for (int k = 0; k < num_views; ++k) {
    VirtualView view;
    view.frame = num_views == 1 ? 0 : static_cast<int>(std::lround(double(k) * (num_frames - 1) / (num_views - 1)));
    view.camera = VirtualCamera(cameras[view.frame], options.image_scale);
    view.world_from_camera = world_from_camera[view.frame];
    result.views.push_back(std::move(view));
  }
  const int min_pixels = static_cast<int>(std::ceil(options.min_region_share * result.views[0].camera.width *
                                                    result.views[0].camera.height));
  // Raw maps of the whole cloud, and the projections of the object points cleaned of small regions.
  std::vector<cv::Mat> cleaned(result.views.size());
  tbb::parallel_for(std::size_t{0}, result.views.size(), [&](std::size_t k) {
    VirtualView& view = result.views[k];
    view.raw_depth = ProjectPoints(cloud.points, view.camera, view.world_from_camera, options.splat_radius_m);
    if (!options.refine) return;
    cleaned[k] = ProjectPoints(result.object_cloud.points, view.camera, view.world_from_camera, options.splat_radius_m);
    RemoveSmallRegions(cleaned[k], options.connectivity_relative_depth, min_pixels);
  });
  tbb::parallel_for(std::size_t{0}, result.views.size(), [&](std::size_t k) {
    VirtualView& view = result.views[k];
    if (!options.refine) {
      view.depth = view.raw_depth.clone();
      return;
    }
    std::vector<cv::Mat> warped;
    const int lo = std::max(0, static_cast<int>(k) - options.temporal_radius);
    const int hi = std::min(static_cast<int>(result.views.size()) - 1, static_cast<int>(k) + options.temporal_radius);
    for (int j = lo; j <= hi; ++j) {
      if (j != static_cast<int>(k)) warped.push_back(WarpDepth(result.views[j], cleaned[j], view));
    }
    cv::Mat depth = TemporalAverage(cleaned[k], warped, options.temporal_relative_depth);
    if (options.median_radius_px > 0) depth = MaskedMedian(depth, options.median_radius_px);
    if (options.fill_table) FillTable(view, table, options.table_margin_m, depth);
    view.depth = depth;
  });
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
