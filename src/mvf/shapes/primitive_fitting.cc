#include "mvf/shapes/primitive_fitting.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <opencv2/imgproc.hpp>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/random.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PrimitiveFitOptions, ransac, inlier_threshold_m, extent_quantile, side_normal_max_cos, lying_max_tilt_deg, upright_max_tilt_deg, cuboid_min_tilt_deg, least_squares)

bool PrimitiveFitOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("ransac", ransac)
      .Greater("inlier_threshold_m", inlier_threshold_m, 0)
      .InRange("extent_quantile", extent_quantile, 0.0, 0.2)
      .InOpen("side_normal_max_cos", side_normal_max_cos, 0.0, 1.0)
      .InRange("lying_max_tilt_deg", lying_max_tilt_deg, 0.0, 90.0)
      .InRange("upright_max_tilt_deg", upright_max_tilt_deg, 0.0, 90.0)
      .InRange("cuboid_min_tilt_deg", cuboid_min_tilt_deg, 0.0, 90.0);
}

std::pair<double, double> SurfaceInliers(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                                         double threshold) {
  if (points.empty()) return {0.0, 0.0};
  const Rigid3d shape_from_world = shape.world_from_shape.Inverse();
  std::size_t inliers = 0;
  double sum_sq = 0;
  for (const Eigen::Vector3d& p_in_world : points) {
    const double d = std::abs(shape.SignedDistanceInShape(shape_from_world * p_in_world));
    if (d < threshold) {
      ++inliers;
      sum_sq += d * d;
    }
  }
  return {static_cast<double>(inliers) / points.size(), inliers ? std::sqrt(sum_sq / inliers) : 0.0};
}

double NormalConsistentShare(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& normals, double threshold, double min_cos) {
  THROW_CHECK(points.size() == normals.size());
  if (points.empty()) return 0;
  const Rigid3d shape_from_world = shape.world_from_shape.Inverse();
  const Eigen::Matrix3d rotation = shape_from_world.RotationMatrix();
  auto distance = [&](const Eigen::Vector3d& p) { return shape.SignedDistanceInShape(p); };
  constexpr double kStep = 1e-4;  // central differences of the signed distance, metres
  std::size_t consistent = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = shape_from_world * points[i];
    if (std::abs(distance(p)) >= threshold) continue;
    Eigen::Vector3d gradient;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d step = kStep * Eigen::Vector3d::Unit(axis);
      gradient[axis] = distance(p + step) - distance(p - step);
    }
    const double norm = gradient.norm();
    consistent += norm > 0 && gradient.dot(rotation * normals[i]) >= min_cos * norm;
  }
  return static_cast<double>(consistent) / points.size();
}

namespace {

// How much more of the points a less constrained model (a free cylinder axis, a tilted box) must
// explain to replace the constrained one.
constexpr double kClearlyMore = 0.05;

// A few parameters, many residuals: dense QR, which also copes with the gauge freedom of a free
// axis (a point on it may slide along it), quietly.
ceres::Solver::Options SmallProblemOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 30;
  options.logging_type = ceres::SILENT;
  return options;
}

double Quantile(std::vector<double> values, double q) {
  CHECK(!values.empty());
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// Points and normals in the table frame (z up, the plane at z = 0).
struct TableFramePoints {
  std::vector<Eigen::Vector3d> p, n;
};

TableFramePoints ToTableFrame(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                              const TablePlane& table) {
  const Rigid3d table_from_world = table.world_from_table.Inverse();
  TableFramePoints out;
  out.p.reserve(points.size());
  out.n.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.p.push_back(table_from_world * points[i]);
    out.n.push_back(table_from_world.rotation * normals[i]);
  }
  return out;
}

std::optional<PrimitiveFit> Scored(const Primitive& shape, const std::vector<Eigen::Vector3d>& points,
                                   const PrimitiveFitOptions& options) {
  const auto [ratio, rms] = SurfaceInliers(shape, points, options.inlier_threshold_m);
  return PrimitiveFit{shape, ratio, rms};
}

// --- Upright cylinder: circle in the table's xy plane.
struct Circle {
  Eigen::Vector2d centre;
  double radius;
};

class CircleEstimator {
 public:
  using Model = Circle;
  static constexpr int kSampleSize = 3;
  explicit CircleEstimator(const std::vector<Eigen::Vector2d>& points) : points_(points) {}
  std::size_t NumData() const { return points_.size(); }
  bool Estimate(const std::size_t* sample, Model* model) const {
    const Eigen::Vector2d a = points_[sample[0]], b = points_[sample[1]], c = points_[sample[2]];
    // Circumcentre: |x - a|^2 = |x - b|^2 = |x - c|^2 is linear in x.
    Eigen::Matrix2d m;
    m << (b - a).transpose(), (c - a).transpose();
    const Eigen::Vector2d rhs(0.5 * (b.squaredNorm() - a.squaredNorm()), 0.5 * (c.squaredNorm() - a.squaredNorm()));
    if (std::abs(m.determinant()) < 1e-12) return false;
    model->centre = m.inverse() * rhs;
    model->radius = (a - model->centre).norm();
    return model->radius < 0.5;
  }
  double Residual(const Model& model, std::size_t i) const {
    return std::abs((points_[i] - model.centre).norm() - model.radius);
  }

 private:
  const std::vector<Eigen::Vector2d>& points_;
};

struct CircleResidual {
  Eigen::Vector2d p;
  template <typename T>
  bool operator()(const T* circle, T* residual) const {
    const T dx = T(p.x()) - circle[0], dy = T(p.y()) - circle[1];
    residual[0] = ceres::sqrt(dx * dx + dy * dy + T(1e-18)) - circle[2];
    return true;
  }
};

std::optional<PrimitiveFit> FitUprightCylinder(const TableFramePoints& local, const std::vector<Eigen::Vector3d>& points,
                                               const TablePlane& table, const PrimitiveFitOptions& options) {
  std::vector<Eigen::Vector2d> side, top;
  std::vector<double> heights;
  for (std::size_t i = 0; i < local.p.size(); ++i) {
    heights.push_back(local.p[i].z());
    if (std::abs(local.n[i].z()) < options.side_normal_max_cos) side.push_back(local.p[i].head<2>());
    else if (local.n[i].z() > 0) top.push_back(local.p[i].head<2>());
  }
  const double top_height = Quantile(heights, 1 - options.extent_quantile);
  if (top_height < 0.005) return std::nullopt;
  Circle circle;
  if (side.size() >= std::max<std::size_t>(10, local.p.size() / 10)) {
    const RansacResult<Circle> found = Ransac(CircleEstimator(side), options.ransac);
    if (!found.model) return std::nullopt;
    circle = *found.model;
    if (options.least_squares) {
      double params[3] = {circle.centre.x(), circle.centre.y(), circle.radius};
      ceres::Problem problem;
      for (std::size_t i = 0; i < side.size(); ++i) {
        if (!found.inliers[i]) continue;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CircleResidual, 1, 3>(new CircleResidual{side[i]}),
                                 new ceres::HuberLoss(options.ransac.inlier_threshold), params);
      }
      ceres::Solver::Options solver = SmallProblemOptions();
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      circle = {Eigen::Vector2d(params[0], params[1]), params[2]};
    }
  } else if (top.size() >= 10) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : top) mean += p;
    mean /= static_cast<double>(top.size());
    double second_moment = 0;
    for (const Eigen::Vector2d& p : top) second_moment += (p - mean).squaredNorm();
    circle = {mean, std::sqrt(2 * second_moment / top.size())};
  } else {
    return std::nullopt;
  }
  if (!(circle.radius > 0.003 && circle.radius < 0.5)) return std::nullopt;
  const Rigid3d table_from_shape(Eigen::Quaterniond::Identity(),
                                 Eigen::Vector3d(circle.centre.x(), circle.centre.y(), 0.5 * top_height));
  return Scored(Primitive::Cylinder(table.world_from_table * table_from_shape, circle.radius, top_height), points,
                options);
}

// --- Free-axis cylinder.
struct AxisCylinder {
  Eigen::Vector3d point, axis;  // a point on the axis, unit axis
  double radius;
};

double DistanceToAxis(const AxisCylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - c.point;
  return (d - d.dot(c.axis) * c.axis).norm();
}

class AxisCylinderEstimator {
 public:
  using Model = AxisCylinder;
  static constexpr int kSampleSize = 2;
  AxisCylinderEstimator(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals)
      : points_(points), normals_(normals) {}
  std::size_t NumData() const { return points_.size(); }
  bool Estimate(const std::size_t* sample, Model* model) const {
    const Eigen::Vector3d &p1 = points_[sample[0]], &p2 = points_[sample[1]];
    const Eigen::Vector3d &n1 = normals_[sample[0]], &n2 = normals_[sample[1]];
    const Eigen::Vector3d axis = n1.cross(n2);
    if (axis.norm() < 0.17) return false;  // normals within 10 degrees: no axis
    model->axis = axis.normalized();
    // On the axis: p1 - r1 n1 = p2 - r2 n2 (least squares over r1, r2).
    Eigen::Matrix<double, 3, 2> m;
    m << n1, -n2;
    const Eigen::Vector2d r = m.colPivHouseholderQr().solve(p1 - p2);
    model->radius = 0.5 * (r.x() + r.y());
    model->point = p1 - r.x() * n1;
    return model->radius > 0.003 && model->radius < 0.5 && std::abs(r.x() - r.y()) < 0.5 * model->radius;
  }
  double Residual(const Model& model, std::size_t i) const {
    return std::abs(DistanceToAxis(model, points_[i]) - model.radius);
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
  const std::vector<Eigen::Vector3d>& normals_;
};

struct AxisCylinderResidual {
  Eigen::Vector3d p;
  template <typename T>
  bool operator()(const T* point, const T* axis, const T* radius, T* residual) const {
    const Eigen::Matrix<T, 3, 1> d(T(p.x()) - point[0], T(p.y()) - point[1], T(p.z()) - point[2]);
    const Eigen::Matrix<T, 3, 1> a(axis[0], axis[1], axis[2]);
    const Eigen::Matrix<T, 3, 1> radial = d - d.dot(a) * a;
    residual[0] = ceres::sqrt(radial.squaredNorm() + T(1e-18)) - radius[0];
    return true;
  }
};

// A cylinder lying on the table: axis (cos yaw, sin yaw, 0) through (cx, cy, r).
struct LyingCylinderResidual {
  Eigen::Vector3d p;  // table frame
  template <typename T>
  bool operator()(const T* c, T* residual) const {
    // c = yaw, cx, cy, r.
    const Eigen::Matrix<T, 3, 1> axis(ceres::cos(c[0]), ceres::sin(c[0]), T(0.0));
    const Eigen::Matrix<T, 3, 1> d(T(p.x()) - c[1], T(p.y()) - c[2], T(p.z()) - c[3]);
    const Eigen::Matrix<T, 3, 1> radial = d - d.dot(axis) * axis;
    residual[0] = ceres::sqrt(radial.squaredNorm() + T(1e-18)) - c[3];
    return true;
  }
};

std::optional<PrimitiveFit> FitFreeCylinder(const TableFramePoints& local, const std::vector<Eigen::Vector3d>& points,
                                            const TablePlane& table, const PrimitiveFitOptions& options,
                                            double* tilt_from_normal_deg) {
  const RansacResult<AxisCylinder> found = Ransac(AxisCylinderEstimator(local.p, local.n), options.ransac);
  if (!found.model) return std::nullopt;
  AxisCylinder c = *found.model;
  // Least squares on the inliers (a model RANSAC kept with none has nothing to refine, and Ceres
  // refuses a manifold for a block no residual uses).
  if (options.least_squares && found.num_inliers > 0) {
    double point[3] = {c.point.x(), c.point.y(), c.point.z()}, axis[3] = {c.axis.x(), c.axis.y(), c.axis.z()};
    double radius = c.radius;
    ceres::Problem problem;
    for (std::size_t i = 0; i < local.p.size(); ++i) {
      if (!found.inliers[i]) continue;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<AxisCylinderResidual, 1, 3, 3, 1>(new AxisCylinderResidual{local.p[i]}),
          new ceres::HuberLoss(options.ransac.inlier_threshold), point, axis, &radius);
    }
    problem.SetManifold(axis, new ceres::SphereManifold<3>());
    ceres::Solver::Options solver = SmallProblemOptions();
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    c = {Eigen::Vector3d(point[0], point[1], point[2]), Eigen::Vector3d(axis[0], axis[1], axis[2]).normalized(), radius};
  }
  if (!(c.radius > 0.003 && c.radius < 0.5)) return std::nullopt;
  *tilt_from_normal_deg = std::acos(std::min(1.0, std::abs(c.axis.z()))) * 180 / M_PI;
  if (90 - *tilt_from_normal_deg <= options.lying_max_tilt_deg) {
    // Lying: the axis in the table plane, the solid resting on it; least squares under that
    // constraint.
    const Eigen::Vector3d foot = c.point - c.point.z() / c.axis.z() * c.axis;  // may be far if axis.z ~ 0
    const Eigen::Vector3d start = std::abs(c.axis.z()) > 1e-3 && foot.allFinite() ? foot : c.point;
    double lying[4] = {std::atan2(c.axis.y(), c.axis.x()), start.x(), start.y(), c.radius};
    if (options.least_squares) {
      ceres::Problem problem;
      for (std::size_t i = 0; i < local.p.size(); ++i) {
        if (!found.inliers[i]) continue;
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<LyingCylinderResidual, 1, 4>(new LyingCylinderResidual{local.p[i]}),
            new ceres::HuberLoss(options.ransac.inlier_threshold), lying);
      }
      ceres::Solver::Options solver = SmallProblemOptions();
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
    }
    c.axis = Eigen::Vector3d(std::cos(lying[0]), std::sin(lying[0]), 0);
    c.point = Eigen::Vector3d(lying[1], lying[2], lying[3]);
    c.radius = lying[3];
    if (!(c.radius > 0.003 && c.radius < 0.5)) return std::nullopt;
  }
  std::vector<double> along;
  for (std::size_t i = 0; i < local.p.size(); ++i) {
    if (found.inliers[i]) along.push_back(c.axis.dot(local.p[i] - c.point));
  }
  if (along.size() < 10) return std::nullopt;
  const double lo = Quantile(along, options.extent_quantile), hi = Quantile(along, 1 - options.extent_quantile);
  if (hi - lo < 0.005) return std::nullopt;
  const Rigid3d table_from_shape(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), c.axis),
                                 c.point + 0.5 * (lo + hi) * c.axis);
  return Scored(Primitive::Cylinder(table.world_from_table * table_from_shape, c.radius, hi - lo), points, options);
}

// --- Upright cuboid.
struct BoxParams {
  double yaw, cx, cy, hx, hy, top;
};

BoxParams BoxAtYaw(const TableFramePoints& local, double yaw, double quantile) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  std::vector<double> xs, ys, zs;
  for (const Eigen::Vector3d& p : local.p) {
    xs.push_back(c * p.x() + s * p.y());
    ys.push_back(-s * p.x() + c * p.y());
    zs.push_back(p.z());
  }
  const double x0 = Quantile(xs, quantile), x1 = Quantile(xs, 1 - quantile);
  const double y0 = Quantile(ys, quantile), y1 = Quantile(ys, 1 - quantile);
  const double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
  return {yaw, c * mx - s * my, s * mx + c * my, 0.5 * (x1 - x0), 0.5 * (y1 - y0), Quantile(zs, 1 - quantile)};
}

Primitive BoxPrimitive(const BoxParams& b, const TablePlane& table) {
  const Rigid3d table_from_shape(Eigen::Quaterniond(Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ())),
                                 Eigen::Vector3d(b.cx, b.cy, 0.5 * b.top));
  return Primitive::Cuboid(table.world_from_table * table_from_shape,
                           Eigen::Vector3d(2 * b.hx, 2 * b.hy, b.top).cwiseMax(1e-4));
}

struct BoxResidual {
  Eigen::Vector3d p;  // table frame
  template <typename T>
  bool operator()(const T* b, T* residual) const {
    // b = yaw, cx, cy, hx, hy, top.
    const T c = ceres::cos(b[0]), s = ceres::sin(b[0]);
    const T dx = T(p.x()) - b[1], dy = T(p.y()) - b[2];
    const Eigen::Matrix<T, 3, 1> q(c * dx + s * dy, -s * dx + c * dy, T(p.z()) - T(0.5) * b[5]);
    const Eigen::Matrix<T, 3, 1> half(b[3], b[4], T(0.5) * b[5]);
    residual[0] = BoxSignedDistance<T>(q, half);
    return true;
  }
};

// Least squares on yaw, centre, sizes and top from `start`; `start_fit` where that explains fewer points.
PrimitiveFit RefineUprightBox(const TableFramePoints& local, const std::vector<Eigen::Vector3d>& points,
                              const TablePlane& table, const PrimitiveFitOptions& options, const BoxParams& start,
                              const PrimitiveFit& start_fit) {
  double b[6] = {start.yaw, start.cx, start.cy, start.hx, start.hy, start.top};
  ceres::Problem problem;
  for (const Eigen::Vector3d& p : local.p) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BoxResidual, 1, 6>(new BoxResidual{p}),
                             new ceres::HuberLoss(options.ransac.inlier_threshold), b);
  }
  for (int i = 3; i < 6; ++i) problem.SetParameterLowerBound(b, i, 0.001);
  ceres::Solver::Options solver = SmallProblemOptions();
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  const std::optional<PrimitiveFit> refined = Scored(BoxPrimitive({b[0], b[1], b[2], b[3], b[4], b[5]}, table), points, options);
  return refined->inlier_ratio >= start_fit.inlier_ratio ? *refined : start_fit;
}

// --- Tilted cuboid (a box leaning on another, or on an edge): its axes from pairs of roughly
// orthogonal normals, RANSAC style (the frame that the most normals lie within 15 deg of), its
// extents from quantiles along them, then grown along its most vertical axis down to the table.
// `tilt_deg`: that axis's angle from the table normal.
std::optional<PrimitiveFit> FitTiltedCuboid(const TableFramePoints& local, const std::vector<Eigen::Vector3d>& points,
                                            const TablePlane& table, const PrimitiveFitOptions& options,
                                            double* tilt_deg) {
  const std::size_t n = local.n.size();
  const double aligned = std::cos(15 * M_PI / 180);
  Rng rng(options.ransac.seed);
  Eigen::Matrix3d best_axes = Eigen::Matrix3d::Identity();
  std::size_t best_count = 0;
  for (int k = 0; k < 64; ++k) {
    const Eigen::Vector3d& a = local.n[rng.UniformInt(0, static_cast<int>(n) - 1)];
    const Eigen::Vector3d& b = local.n[rng.UniformInt(0, static_cast<int>(n) - 1)];
    if (std::abs(a.dot(b)) > 0.15) continue;
    Eigen::Matrix3d axes;
    axes.col(0) = a.normalized();
    axes.col(1) = (b - b.dot(axes.col(0)) * axes.col(0)).normalized();
    axes.col(2) = axes.col(0).cross(axes.col(1));
    std::size_t count = 0;
    for (const Eigen::Vector3d& normal : local.n) count += (axes.transpose() * normal).cwiseAbs().maxCoeff() > aligned;
    if (count > best_count) {
      best_count = count;
      best_axes = axes;
    }
  }
  if (best_count < 10) return std::nullopt;
  // The axes from all the normals near them: the rotation nearest to their signed sums.
  Eigen::Matrix3d sums = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& normal : local.n) {
    const Eigen::Vector3d along = best_axes.transpose() * normal;
    int axis = 0;
    if (along.cwiseAbs().maxCoeff(&axis) > aligned) sums.col(axis) += (along[axis] < 0 ? -1.0 : 1.0) * normal;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sums, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d flip = Eigen::Matrix3d::Identity();
  flip(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  best_axes = svd.matrixU() * flip * svd.matrixV().transpose();
  // The most vertical axis last, pointing up; right-handed.
  int up = 0;
  best_axes.row(2).cwiseAbs().maxCoeff(&up);
  Eigen::Matrix3d axes;
  axes.col(2) = best_axes.col(up) * (best_axes(2, up) < 0 ? -1 : 1);
  axes.col(0) = best_axes.col((up + 1) % 3);
  axes.col(1) = axes.col(2).cross(axes.col(0));
  *tilt_deg = std::acos(std::clamp(axes(2, 2), -1.0, 1.0)) * 180 / M_PI;
  Eigen::Vector3d low, high;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> along;
    for (const Eigen::Vector3d& p : local.p) along.push_back(axes.col(k).dot(p));
    low[k] = Quantile(along, options.extent_quantile);
    high[k] = Quantile(along, 1 - options.extent_quantile);
  }
  // Down to the table: the lowest corner on the plane.
  Eigen::Vector3d centre = axes * (0.5 * (low + high));
  Eigen::Vector3d size = high - low;
  const double lowest = centre.z() - 0.5 * (axes.row(2).transpose().cwiseAbs().cwiseProduct(size)).sum();
  if (lowest > 0 && axes(2, 2) > 0.5) {
    const double grow = lowest / axes(2, 2);
    size.z() += grow;
    centre -= 0.5 * grow * axes.col(2);
  }
  if ((size.array() < 0.004).any()) return std::nullopt;
  const Rigid3d table_from_shape(Eigen::Quaterniond(axes), centre);
  return Scored(Primitive::Cuboid(table.world_from_table * table_from_shape, size), points, options);
}

// The checks both fits start with, and the points in the table frame; nullopt for fewer than 10.
std::optional<TableFramePoints> PrepareFit(const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                           const PrimitiveFitOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(points.size() == normals.size());
  if (points.size() < 10) return std::nullopt;
  return ToTableFrame(points, normals, table);
}

}  // namespace

std::optional<PrimitiveFit> FitCylinder(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                        const PrimitiveFitOptions& options) {
  const std::optional<TableFramePoints> prepared = PrepareFit(points, normals, table, options);
  if (!prepared) return std::nullopt;
  const TableFramePoints& local = *prepared;
  const std::optional<PrimitiveFit> upright = FitUprightCylinder(local, points, table, options);
  double tilt_deg = 0;
  const std::optional<PrimitiveFit> free = FitFreeCylinder(local, points, table, options, &tilt_deg);
  if (!free || tilt_deg <= options.upright_max_tilt_deg) return upright;
  if (!upright) return free;
  // The constrained model wins unless the free axis explains clearly more.
  return free->inlier_ratio > upright->inlier_ratio + kClearlyMore ? free : upright;
}

std::optional<PrimitiveFit> FitCuboid(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                      const PrimitiveFitOptions& options) {
  const std::optional<TableFramePoints> prepared = PrepareFit(points, normals, table, options);
  if (!prepared) return std::nullopt;
  const TableFramePoints& local = *prepared;
  // Yaw candidates (modulo 90 degrees): the mean of the side normals' directions (on the circle
  // of 4 yaw), single side normals, and the footprint's minimum-area rectangle.
  std::vector<double> side_yaws;
  double sum_c = 0, sum_s = 0;
  for (const Eigen::Vector3d& n : local.n) {
    if (std::abs(n.z()) >= options.side_normal_max_cos) continue;
    const double yaw = std::atan2(n.y(), n.x());
    side_yaws.push_back(yaw);
    sum_c += std::cos(4 * yaw);
    sum_s += std::sin(4 * yaw);
  }
  std::vector<double> candidates;
  if (!side_yaws.empty()) candidates.push_back(0.25 * std::atan2(sum_s, sum_c));
  Rng rng(options.ransac.seed);
  for (int k = 0; k < 16 && !side_yaws.empty(); ++k) {
    candidates.push_back(side_yaws[rng.UniformInt(0, static_cast<int>(side_yaws.size()) - 1)]);
  }
  std::vector<cv::Point2f> footprint;
  for (const Eigen::Vector3d& p : local.p) footprint.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  candidates.push_back(cv::minAreaRect(footprint).angle * M_PI / 180);
  std::optional<PrimitiveFit> best;
  BoxParams best_params{};
  for (double yaw : candidates) {
    const BoxParams params = BoxAtYaw(local, yaw, options.extent_quantile);
    if (params.top < 0.005 || params.hx < 0.002 || params.hy < 0.002) continue;
    const std::optional<PrimitiveFit> fit = Scored(BoxPrimitive(params, table), points, options);
    if (!best || fit->inlier_ratio > best->inlier_ratio) {
      best = fit;
      best_params = params;
    }
  }
  std::optional<PrimitiveFit> upright;
  if (best) upright = options.least_squares ? RefineUprightBox(local, points, table, options, best_params, *best) : *best;
  // The upright box wins unless a tilted one explains clearly more, as for cylinders. (No box's
  // most vertical axis is tilted more than 55 deg, so 90 means upright only: nothing to fit.)
  if (options.cuboid_min_tilt_deg >= 90) return upright;
  double tilt_deg = 0;
  const std::optional<PrimitiveFit> tilted = FitTiltedCuboid(local, points, table, options, &tilt_deg);
  if (!tilted || tilt_deg < options.cuboid_min_tilt_deg) return upright;
  if (!upright || tilted->inlier_ratio > upright->inlier_ratio + kClearlyMore) return tilted;
  return upright;
}

std::optional<PrimitiveFit> FitPrimitive(Primitive::Type type, const std::vector<Eigen::Vector3d>& points,
                                         const std::vector<Eigen::Vector3d>& normals, const TablePlane& table,
                                         const PrimitiveFitOptions& options) {
  return type == Primitive::Type::kCuboid ? FitCuboid(points, normals, table, options)
                                          : FitCylinder(points, normals, table, options);
}

}  // namespace mvf
