#include "mvf/optim/table_plane.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <spdlog/fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {
namespace {

// Plane through three points for the RANSAC template.
class PlaneEstimator {
 public:
  using Model = Eigen::Vector4d;
  static constexpr int kSampleSize = 3;
  explicit PlaneEstimator(const std::vector<Eigen::Vector3d>& points) : points_(points) {}
  std::size_t NumData() const { return points_.size(); }
  bool Estimate(const std::size_t* sample, Model* model) const {
    const Eigen::Vector3d n = (points_[sample[1]] - points_[sample[0]]).cross(points_[sample[2]] - points_[sample[0]]);
    const double norm = n.norm();
    if (norm < 1e-12) return false;
    model->head<3>() = n / norm;
    model->w() = -model->head<3>().dot(points_[sample[0]]);
    return true;
  }
  double Residual(const Model& model, std::size_t i) const {
    return std::abs(model.head<3>().dot(points_[i]) + model.w());
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
};

// Least-squares plane (centroid and smallest principal direction) of `points`.
Eigen::Vector4d FitPlane(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d* centroid) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d n = solver.eigenvectors().col(0).normalized();
  *centroid = mean;
  return Eigen::Vector4d(n.x(), n.y(), n.z(), -n.dot(mean));
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(TablePlaneOptions, ransac, max_sample_points, max_planes, min_inlier_share, min_camera_share, min_camera_height, max_under_share, max_support_depth, max_support_rounds, min_lowered_share, min_support_area_m2, hull_margin_m, max_tilt_deg)

bool TablePlaneOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("ransac", ransac)
      .AtLeast("max_sample_points", max_sample_points, 100)
      .AtLeast("max_planes", max_planes, 1)
      .InOpenClosed("min_inlier_share", min_inlier_share, 0.0, 1.0)
      .InOpenClosed("min_camera_share", min_camera_share, 0.0, 1.0)
      .Greater("min_camera_height", min_camera_height, 0)
      .InRange("max_under_share", max_under_share, 0.0, 1.0)
      .Greater("max_support_depth", max_support_depth, 0)
      .AtLeast("max_support_rounds", max_support_rounds, 0)
      .InRange("min_lowered_share", min_lowered_share, 0.0, 1.0)
      .AtLeast("min_support_area_m2", min_support_area_m2, 0.0)
      .AtLeast("hull_margin_m", hull_margin_m, 0.0)
      .InOpenClosed("max_tilt_deg", max_tilt_deg, 0.0, 90.0);
}

bool TablePlane::OverTable(const Eigen::Vector3d& p_in_world, double margin) const {
  if (hull.size() < 3) return false;
  const Eigen::Vector3d p = world_from_table.Inverse() * p_in_world;
  // Signed distance outside each edge line of the CCW hull; inside the grown hull when every one
  // is at most `margin` (a polygon grown with mitred corners).
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d edge = (hull[(i + 1) % hull.size()] - a).normalized();
    const double outside = edge.y() * (p.x() - a.x()) - edge.x() * (p.y() - a.y());
    if (outside > margin) return false;
  }
  return true;
}

namespace {

// Cells of a plane's frame that hold points (x, y in that frame): 2 cm, or coarser so that there
// are at most 1000 a side.
class PlaneGrid {
 public:
  explicit PlaneGrid(const std::vector<Eigen::Vector2d>& points) {
    Eigen::Vector2d high = -low_;
    for (const Eigen::Vector2d& p : points) {
      low_ = low_.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    if (points.empty()) return;
    cell_ = std::max(0.02, (high - low_).maxCoeff() / 1000);
    occupied_ = cv::Mat::zeros(Cell(high).y + 1, Cell(high).x + 1, CV_8U);
    for (const Eigen::Vector2d& p : points) occupied_.at<uchar>(Cell(p)) = 1;
  }
  cv::Point Cell(const Eigen::Vector2d& p) const {
    return cv::Point(static_cast<int>((p.x() - low_.x()) / cell_), static_cast<int>((p.y() - low_.y()) / cell_));
  }
  bool Inside(const cv::Point& c) const { return c.x >= 0 && c.y >= 0 && c.x < occupied_.cols && c.y < occupied_.rows; }
  double cell() const { return cell_; }
  const cv::Mat& occupied() const { return occupied_; }

 private:
  Eigen::Vector2d low_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  double cell_ = 0.02;
  cv::Mat occupied_;
};

// How far along `camera`'s optical axis it meets `table`'s plane from the side the normal faces;
// nullopt where the camera looks away from that side or the plane lies behind it.
std::optional<double> AxisDistance(const TablePlane& table, const Rigid3d& camera) {
  const double along = table.normal().dot(camera.rotation * Eigen::Vector3d::UnitZ());
  if (along >= 0) return std::nullopt;
  const double t = -table.Height(camera.translation) / along;
  if (!(t > 0)) return std::nullopt;
  return t;
}

// Gaps narrower than this between parts of a table top (an object's footprint, a row of them, a
// patch the stereo left empty) do not split it; a counter or a cabinet top at the table's height
// stands farther off.
constexpr double kTopGap = 0.2;  // metres

// The part of a plane's inliers (x, y in its frame) that is the table top the cameras look at:
// the inliers are joined where less than kTopGap apart; of the parts, the one whose convex hull
// most cameras' optical axes cross the plane in (grown by 5 cm), the one with the most inliers on
// a tie. A plane's inliers also hold whatever crosses its height (a wall, a counter, a cabinet
// top across the room), which a hull of all of them would take for table.
std::vector<cv::Point2f> LookedAtTop(const TablePlane& table, const std::vector<Eigen::Vector2d>& foot,
                                     const std::vector<Rigid3d>& world_from_camera) {
  const PlaneGrid grid(foot);
  std::vector<cv::Point2f> all;
  for (const Eigen::Vector2d& p : foot) all.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  if (foot.empty() || world_from_camera.empty()) return all;
  const int radius = static_cast<int>(std::ceil(0.5 * kTopGap / grid.cell()));
  cv::Mat joined;
  cv::dilate(grid.occupied(), joined, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));
  cv::Mat labels;
  const int count = cv::connectedComponents(joined, labels, 8, CV_32S);
  if (count <= 2) return all;  // one part
  std::vector<std::vector<cv::Point2f>> parts(count);
  for (std::size_t i = 0; i < foot.size(); ++i) parts[labels.at<int>(grid.Cell(foot[i]))].push_back(all[i]);
  std::vector<std::vector<cv::Point2f>> hulls(count);
  for (int label = 1; label < count; ++label) {
    if (!parts[label].empty()) cv::convexHull(parts[label], hulls[label]);
  }
  std::vector<int> looked_at(count, 0);
  const Rigid3d table_from_world = table.world_from_table.Inverse();
  for (const Rigid3d& camera : world_from_camera) {
    const std::optional<double> t = AxisDistance(table, camera);
    if (!t) continue;
    const Eigen::Vector3d hit = table_from_world * (camera.translation + *t * (camera.rotation * Eigen::Vector3d::UnitZ()));
    for (int label = 1; label < count; ++label) {
      if (hulls[label].size() >= 3 &&
          cv::pointPolygonTest(hulls[label], cv::Point2f(static_cast<float>(hit.x()), static_cast<float>(hit.y())), true) > -0.05) {
        ++looked_at[label];
      }
    }
  }
  int chosen = 1;
  for (int label = 2; label < count; ++label) {
    if (std::make_pair(looked_at[label], parts[label].size()) > std::make_pair(looked_at[chosen], parts[chosen].size())) {
      chosen = label;
    }
  }
  return parts[chosen];
}

// The plane's frame and the convex hull of its visible top: the part of the cloud's points within
// `threshold` of it that the cameras look at (LookedAtTop).
TablePlane MakeTable(const Eigen::Vector4d& plane, const Eigen::Vector3d& centroid, const PointCloud& cloud,
                     double threshold, const std::vector<Rigid3d>& world_from_camera) {
  TablePlane table;
  table.plane = plane;
  const Eigen::Vector3d n = plane.head<3>();
  const Eigen::Vector3d x_axis = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
  Eigen::Matrix3d rotation;
  rotation << x_axis, n.cross(x_axis), n;
  table.world_from_table = Rigid3d(Eigen::Quaterniond(rotation), centroid - n * (n.dot(centroid) + plane.w()));
  const Rigid3d table_from_world = table.world_from_table.Inverse();
  std::vector<Eigen::Vector2d> foot;
  for (const Eigen::Vector3f& p : cloud.points) {
    if (std::abs(table.Height(p.cast<double>())) < threshold) foot.push_back((table_from_world * p.cast<double>()).head<2>());
  }
  table.num_inliers = foot.size();
  std::vector<cv::Point2f> hull;
  cv::convexHull(LookedAtTop(table, foot, world_from_camera), hull, /*clockwise=*/false);
  // OpenCV's orientation flag assumes image axes (y down): check the signed area instead.
  double area = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const cv::Point2f& a = hull[i];
    const cv::Point2f& b = hull[(i + 1) % hull.size()];
    area += a.x * b.y - a.y * b.x;
  }
  if (area < 0) std::reverse(hull.begin(), hull.end());
  for (const cv::Point2f& h : hull) table.hull.emplace_back(h.x, h.y);
  return table;
}

// The largest connected patch of `table`'s inliers among `points` (2 cm cells of its frame, 4-
// connected): its area, and how many of `points` lie more than `depth` under the plane over it.
// A plane's inliers can reach far beyond the surface it holds (a wall crossing its height), so
// the patch, not the hull, is what tells a support from the tops of objects.
struct SupportPatch {
  double area_m2 = 0;
  std::size_t under = 0;
};
SupportPatch LargestPatch(const TablePlane& table, const std::vector<Eigen::Vector3d>& points, double threshold,
                          double depth) {
  const Rigid3d table_from_world = table.world_from_table.Inverse();
  std::vector<Eigen::Vector3d> local;
  std::vector<Eigen::Vector2d> on_plane;
  for (const Eigen::Vector3d& p : points) {
    local.push_back(table_from_world * p);
    if (std::abs(local.back().z()) < threshold) on_plane.push_back(local.back().head<2>());
  }
  SupportPatch patch;
  if (on_plane.empty()) return patch;
  const PlaneGrid grid(on_plane);
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(grid.occupied(), labels, stats, centroids, 4, CV_32S);
  int largest = 0;
  for (int label = 1; label < count; ++label) {
    if (largest == 0 || stats.at<int>(label, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = label;
  }
  if (largest == 0) return patch;
  patch.area_m2 = stats.at<int>(largest, cv::CC_STAT_AREA) * grid.cell() * grid.cell();
  for (const Eigen::Vector3d& q : local) {
    if (q.z() >= -depth) continue;
    const cv::Point c = grid.Cell(q.head<2>());
    patch.under += grid.Inside(c) && labels.at<int>(c) == largest;
  }
  return patch;
}

}  // namespace

std::optional<TablePlane> EstimateTablePlane(const PointCloud& cloud, const std::vector<Rigid3d>& world_from_camera,
                                             const TablePlaneOptions& options,
                                             const std::optional<Eigen::Vector3d>& gravity) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(!world_from_camera.empty());
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / options.max_sample_points);
  std::vector<Eigen::Vector3d> remaining;
  for (std::size_t i = 0; i < cloud.size(); i += stride) remaining.push_back(cloud.points[i].cast<double>());
  const std::vector<Eigen::Vector3d> sample = remaining;
  RansacOptions ransac = options.ransac;
  std::vector<TablePlane> candidates;  // largest first
  for (int attempt = 0; attempt < options.max_planes && remaining.size() >= 3; ++attempt) {
    ransac.seed = Rng::DeriveSeed(options.ransac.seed, attempt);
    const RansacResult<Eigen::Vector4d> found = Ransac(PlaneEstimator(remaining), ransac);
    if (!found.model || found.num_inliers < options.min_inlier_share * remaining.size()) break;
    std::vector<Eigen::Vector3d> inliers, outliers;
    for (std::size_t i = 0; i < remaining.size(); ++i) (found.inliers[i] ? inliers : outliers).push_back(remaining[i]);
    Eigen::Vector3d centroid;
    Eigen::Vector4d plane = FitPlane(inliers, &centroid);
    int above = 0, below = 0;
    for (const Rigid3d& camera : world_from_camera) {
      const double h = plane.head<3>().dot(camera.translation) + plane.w();
      above += h > options.min_camera_height;
      below += h < -options.min_camera_height;
    }
    if (below > above) {
      plane = -plane;
      std::swap(above, below);
    }
    if (above < options.min_camera_share * static_cast<double>(world_from_camera.size())) {
      spdlog::debug("table plane: plane {} with {} points has cameras on both sides; trying the next", attempt,
                    inliers.size());
      remaining = std::move(outliers);
      continue;
    }
    // Where gravity is known, a wall, a ramp or a cabinet's face is no table however many points
    // it holds.
    if (gravity && -gravity->dot(plane.head<3>()) < std::cos(options.max_tilt_deg * M_PI / 180)) {
      spdlog::debug("table plane: plane {} with {} points is tilted beyond {} deg from gravity; trying the next",
                    attempt, inliers.size(), options.max_tilt_deg);
      remaining = std::move(outliers);
      continue;
    }
    // The plane the objects stand on has nothing just under it. A plane through part of the table
    // and the tops of flat boxes on the other part, tilted a few degrees, can hold more points
    // than the table itself; the part of the table it leaves under it tells. The plane of those
    // points, refitted to them and the inliers it shares with them, is the next guess.
    for (int lower = 0; lower < options.max_support_rounds; ++lower) {
      std::vector<Eigen::Vector3d> under;
      for (const Eigen::Vector3d& p : remaining) {
        const double h = plane.head<3>().dot(p) + plane.w();
        if (h < -3 * options.ransac.inlier_threshold && h > -options.max_support_depth) under.push_back(p);
      }
      if (under.size() < 3 || under.size() < options.max_under_share * inliers.size()) break;
      ransac.seed = Rng::DeriveSeed(options.ransac.seed, 1000 + lower);
      const RansacResult<Eigen::Vector4d> found_under = Ransac(PlaneEstimator(under), ransac);
      if (!found_under.model) break;
      std::vector<Eigen::Vector3d> lowered_inliers;
      for (const Eigen::Vector3d& p : remaining) {
        if (std::abs(found_under.model->head<3>().dot(p) + found_under.model->w()) < options.ransac.inlier_threshold) {
          lowered_inliers.push_back(p);
        }
      }
      // The table holds about as many points as the plane it hides under (the edge of a table
      // seen from the side lies under it too, and holds few).
      if (lowered_inliers.size() < 3 || lowered_inliers.size() < options.min_lowered_share * inliers.size()) break;
      Eigen::Vector4d candidate = FitPlane(lowered_inliers, &centroid);
      if (candidate.head<3>().dot(plane.head<3>()) < 0) candidate = -candidate;
      spdlog::debug("table plane: {} points under plane {} ({} inliers): lowered to one of {} inliers", under.size(),
                    attempt, inliers.size(), lowered_inliers.size());
      plane = candidate;
      inliers = std::move(lowered_inliers);
    }
    // Inliers of the refined plane over the whole cloud.
    TablePlane table = MakeTable(plane, centroid, cloud, options.ransac.inlier_threshold, world_from_camera);
    // Beside the first, a candidate is a surface larger than the objects that stand on it, with
    // nothing under it: not a box top, nor the plane of several box tops (the sides of the boxes
    // lie under their tops); and another surface than the earlier ones, not a second sheet of one
    // of them a few millimetres off (max_support_depth at least from each it is parallel to).
    const bool distinct = std::all_of(candidates.begin(), candidates.end(), [&](const TablePlane& earlier) {
      return std::abs(earlier.normal().dot(table.normal())) < std::cos(10 * M_PI / 180) ||
             std::abs(earlier.Height(table.world_from_table.translation)) >= options.max_support_depth;
    });
    const SupportPatch patch =
        candidates.empty() ? SupportPatch{}
                           : LargestPatch(table, sample, options.ransac.inlier_threshold, 3 * options.ransac.inlier_threshold);
    const std::size_t sampled_inliers = table.num_inliers / stride;
    if (candidates.empty() || (distinct && patch.area_m2 >= options.min_support_area_m2 &&
                               patch.under <= options.max_under_share * sampled_inliers)) {
      candidates.push_back(std::move(table));
    } else {
      spdlog::debug("table plane: plane {} ({} inliers, a patch of {:.3f} m^2, {} points under it{}) is no support",
                    attempt, table.num_inliers, patch.area_m2, patch.under, distinct ? "" : ", a sheet of an earlier one");
    }
    std::vector<Eigen::Vector3d> rest;
    for (const Eigen::Vector3d& p : remaining) {
      if (std::abs(plane.head<3>().dot(p) + plane.w()) >= options.ransac.inlier_threshold) rest.push_back(p);
    }
    remaining = std::move(rest);
  }
  if (candidates.empty()) return std::nullopt;
  // Among floors, counters and walls the cameras look down on, the table is the one they look at:
  // per camera, the candidate its optical axis meets first inside that candidate's hull (grown by
  // hull_margin_m); the candidate most cameras meet first, the largest on a tie (none met: the
  // largest).
  std::vector<int> met_first(candidates.size(), 0);
  for (const Rigid3d& camera : world_from_camera) {
    const Eigen::Vector3d axis = camera.rotation * Eigen::Vector3d::UnitZ();
    int first = -1;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const std::optional<double> t = AxisDistance(candidates[c], camera);
      if (t && *t < nearest && candidates[c].OverTable(camera.translation + *t * axis, options.hull_margin_m)) {
        nearest = *t;
        first = static_cast<int>(c);
      }
    }
    if (first >= 0) ++met_first[first];
  }
  const std::size_t chosen = std::max_element(met_first.begin(), met_first.end()) - met_first.begin();
  if (candidates.size() > 1) {
    spdlog::debug("table plane: {} candidates; cameras looking at each first: {}; chose {}", candidates.size(),
                  fmt::join(met_first, ", "), chosen);
  }
  return std::move(candidates[chosen]);
}

TablePlane TableOfPlane(const Eigen::Vector4d& plane, const PointCloud& cloud, double threshold,
                        const std::vector<Rigid3d>& world_from_camera) {
  return MakeTable(plane, -plane.w() * plane.head<3>(), cloud, threshold, world_from_camera);
}

}  // namespace mvf
