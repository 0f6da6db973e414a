#include "mvf/optim/table_plane.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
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

MVF_DEFINE_OPTIONS_JSON(TablePlaneOptions, ransac, max_sample_points, max_planes, min_inlier_share, min_camera_share, min_camera_height, max_under_share, max_support_depth, max_support_rounds, min_lowered_share)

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
      .InRange("min_lowered_share", min_lowered_share, 0.0, 1.0);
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

std::optional<TablePlane> EstimateTablePlane(const PointCloud& cloud, const std::vector<Eigen::Vector3d>& camera_centres,
                                             const TablePlaneOptions& options) {
  std::string why;
  THROW_CHECK_MSG(options.Check(&why), << why);
  THROW_CHECK(!camera_centres.empty());
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / options.max_sample_points);
  std::vector<Eigen::Vector3d> remaining;
  for (std::size_t i = 0; i < cloud.size(); i += stride) remaining.push_back(cloud.points[i].cast<double>());
  RansacOptions ransac = options.ransac;
  for (int attempt = 0; attempt < options.max_planes && remaining.size() >= 3; ++attempt) {
    ransac.seed = Rng::DeriveSeed(options.ransac.seed, attempt);
    const RansacResult<Eigen::Vector4d> found = Ransac(PlaneEstimator(remaining), ransac);
    if (!found.model || found.num_inliers < options.min_inlier_share * remaining.size()) return std::nullopt;
    std::vector<Eigen::Vector3d> inliers, outliers;
    for (std::size_t i = 0; i < remaining.size(); ++i) (found.inliers[i] ? inliers : outliers).push_back(remaining[i]);
    Eigen::Vector3d centroid;
    Eigen::Vector4d plane = FitPlane(inliers, &centroid);
    int above = 0, below = 0;
    for (const Eigen::Vector3d& c : camera_centres) {
      const double h = plane.head<3>().dot(c) + plane.w();
      above += h > options.min_camera_height;
      below += h < -options.min_camera_height;
    }
    if (below > above) {
      plane = -plane;
      std::swap(above, below);
    }
    if (above < options.min_camera_share * static_cast<double>(camera_centres.size())) {
      spdlog::debug("table plane: plane {} with {} points has cameras on both sides; trying the next", attempt,
                    inliers.size());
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
    TablePlane table;
    table.plane = plane;
    const Eigen::Vector3d n = plane.head<3>();
    const Eigen::Vector3d x_axis = (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
    Eigen::Matrix3d rotation;
    rotation << x_axis, n.cross(x_axis), n;
    table.world_from_table = Rigid3d(Eigen::Quaterniond(rotation), centroid - n * (n.dot(centroid) + plane.w()));
    const Rigid3d table_from_world = table.world_from_table.Inverse();
    std::vector<cv::Point2f> foot;
    for (const Eigen::Vector3f& p : cloud.points) {
      if (std::abs(table.Height(p.cast<double>())) < options.ransac.inlier_threshold) {
        const Eigen::Vector3d q = table_from_world * p.cast<double>();
        foot.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
      }
    }
    table.num_inliers = foot.size();
    std::vector<cv::Point2f> hull;
    cv::convexHull(foot, hull, /*clockwise=*/false);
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
  return std::nullopt;
}

}  // namespace mvf
