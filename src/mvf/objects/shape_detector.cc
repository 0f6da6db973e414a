#include "mvf/objects/shape_detector.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <limits>
#include <numbers>
#include <sstream>

#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <tbb/parallel_for.h>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/primitive.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {
namespace {

namespace registration = open3d::pipelines::registration;

// Cells of `cell` metres over `box` (model frame): the two per-model lookup grids below.
struct CellGrid {
  Eigen::AlignedBox3d box;
  double cell = 0;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  CellGrid() = default;
  // Over `inner` grown by `margin` on every side.
  CellGrid(const Eigen::AlignedBox3d& inner, double margin, double cell_m) : box(inner), cell(cell_m) {
    box.min().array() -= margin;
    box.max().array() += margin;
    size = (box.sizes() / cell).array().ceil().cast<int>();
  }
  std::size_t NumCells() const { return static_cast<std::size_t>(size.prod()); }
  Eigen::Vector3i CellOf(const Eigen::Vector3d& q) const { return ((q - box.min()) / cell).array().floor().cast<int>(); }
  Eigen::Vector3d Centre(const Eigen::Vector3i& c) const { return box.min() + (c.cast<double>().array() + 0.5).matrix() * cell; }
  // The cell's index, or -1 outside the grid.
  long Index(const Eigen::Vector3i& c) const {
    if ((c.array() < 0).any() || (c.array() >= size.array()).any()) return -1;
    return (static_cast<long>(c.z()) * size.y() + c.y()) * size.x() + c.x();
  }
};

// What the detector keeps of one model: its point pairs, its surface samples (the ICP target and
// the verification's samples) and its extents.
struct ShapeModel {
  const ObjectModel* model = nullptr;
  std::unique_ptr<PointPairModel> pairs;
  open3d::geometry::PointCloud surface;  // model frame, with normals
  std::vector<Eigen::Vector3f> colors;   // the surface samples' albedo, RGB
  Eigen::AlignedBox3d box;  // the mesh's bounding box, model frame
  // Over the box grown by the clutter margin and the depth tolerance, cells of the tolerance:
  // true within about the depth tolerance of the surface (a sample's cell and its 26 neighbours).
  CellGrid near_grid;
  std::vector<char> near_surface;
  // Over the box grown by the ICP distance, cells of half the point spacing: the surface sample
  // nearest to the cell's centre when one is within the ICP distance, else -1. ICP's
  // correspondences are looked up here instead of in a kd-tree (which took most of ICP's time).
  CellGrid icp_grid;
  std::vector<int> nearest_sample;
  int NearestSample(const Eigen::Vector3d& q) const {
    const long index = icp_grid.Index(icp_grid.CellOf(q));
    return index >= 0 ? nearest_sample[index] : -1;
  }
  bool NearSurface(const Eigen::Vector3d& q) const {
    const long index = near_grid.Index(near_grid.CellOf(q));
    return index >= 0 && near_surface[index];
  }
  double min_extent = 0, max_extent = 0;  // of the box
};

struct Candidate {
  int model = -1;
  int cluster = -1;  // index in the clusters' point sets
  Rigid3d world_from_object;
  double coverage = 0, agreement = 0, below_table = 0;
  int views = 0;
  int explained = 0;    // cluster points within the tolerance of the posed surface
  double clutter = 0;   // of the cluster points near the posed model, the share it does not explain
  double lowest = 0;    // height of its lowest surface sample above the table
  double colour = 1;    // share of the agreeing samples whose colour agrees (1 without images)
  double Score() const { return coverage * agreement * colour; }
};

double TableHeight(const Eigen::Vector4d& plane, const Eigen::Vector3d& p) { return plane.head<3>().dot(p) + plane.w(); }

// The points of `cluster` within `radius` of `centre`.
open3d::geometry::PointCloud Crop(const open3d::geometry::PointCloud& cluster, const Eigen::Vector3d& centre, double radius) {
  open3d::geometry::PointCloud near;
  for (std::size_t i = 0; i < cluster.points_.size(); ++i) {
    if ((cluster.points_[i] - centre).squaredNorm() > radius * radius) continue;
    near.points_.push_back(cluster.points_[i]);
    near.normals_.push_back(cluster.normals_[i]);
  }
  return near;
}

// Point-to-plane ICP of `points` (world) onto the model's surface, two rounds with the
// correspondence distance halved, each until the pose moves less than 0.1 mm / 0.01 deg.
// Open3D's estimation step, with correspondences from the model's nearest-sample grid, made
// once per model: RegistrationICP would rebuild a kd-tree for every call, which cost more than
// the ICP itself.
Rigid3d RefineByIcp(const open3d::geometry::PointCloud& points, const ShapeModel& model, const Rigid3d& world_from_object,
                    const ShapeDetectorOptions& options) {
  const registration::TransformationEstimationPointToPlane estimation;
  Eigen::Matrix4d object_from_world = world_from_object.Inverse().ToMatrix();
  open3d::geometry::PointCloud moved = points;
  double distance = options.icp_distance_m;
  for (int round = 0; round < 2; ++round, distance /= 2) {
    for (int iteration = 0; iteration < options.icp_iterations; ++iteration) {
      registration::CorrespondenceSet correspondences;
      for (std::size_t i = 0; i < points.points_.size(); ++i) {
        moved.points_[i] = object_from_world.topLeftCorner<3, 3>() * points.points_[i] + object_from_world.topRightCorner<3, 1>();
        const int nearest = model.NearestSample(moved.points_[i]);
        if (nearest >= 0 && (model.surface.points_[nearest] - moved.points_[i]).squaredNorm() <= distance * distance) {
          correspondences.emplace_back(static_cast<int>(i), nearest);
        }
      }
      if (correspondences.size() < 6) break;
      const Eigen::Matrix4d step = estimation.ComputeTransformation(moved, model.surface, correspondences);
      object_from_world = step * object_from_world;
      const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(step.topLeftCorner<3, 3>())).angle();
      if (step.topRightCorner<3, 1>().norm() < 1e-4 && angle < 1.7e-4) break;
    }
  }
  std::string why;
  const std::optional<Rigid3d> pose = Rigid3d::FromMatrix(object_from_world, 1e-6, &why);
  THROW_CHECK_MSG(pose.has_value(), << "ICP returned a transform that is not rigid: " << why);
  return pose->Inverse();
}

// Fills `explained` and `clutter` of `candidate`: of `points` (world) inside the posed model's box
// grown by the clutter margin, those near its surface (NearSurface: within one to two depth
// tolerances), and the share of the others (a model too small for the object it sits in leaves that object's surface
// around it unexplained; a neighbour touching it, only a band).
void ExplainPoints(const ShapeModel& model, const open3d::geometry::PointCloud& points, Candidate* candidate) {
  const Rigid3d object_from_world = candidate->world_from_object.Inverse();
  int inside = 0, explained = 0;
  for (const Eigen::Vector3d& p : points.points_) {
    const Eigen::Vector3d q = object_from_world * p;
    if (!model.near_grid.box.contains(q)) continue;  // (the box grown by the margin and the tolerance)
    ++inside;
    explained += model.NearSurface(q);
  }
  candidate->explained = explained;
  candidate->clutter = inside > 0 ? 1.0 - static_cast<double>(explained) / inside : 1.0;
}

// The share of (albedo, observed) colour pairs that agree within `tolerance`: a white balance
// (per-channel gains, the ratio of the channel sums, mean 1, clamped to [1 / max_gain,
// max_gain]) for the pose, then per pair the brightness that fits best (the shading), and the
// residual's norm over the observed colour's. 1 for no pairs.
double ColourAgreement(const std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>>& pairs, double tolerance,
                       double max_gain) {
  if (pairs.empty()) return 1.0;
  Eigen::Vector3d albedo_sum = Eigen::Vector3d::Zero(), observed_sum = Eigen::Vector3d::Zero();
  for (const auto& [albedo, observed] : pairs) {
    albedo_sum += albedo.cast<double>();
    observed_sum += observed.cast<double>();
  }
  Eigen::Vector3d gain = observed_sum.cwiseQuotient(albedo_sum.cwiseMax(1e-6));
  gain /= gain.mean();
  gain = gain.cwiseMax(1.0 / max_gain).cwiseMin(max_gain);
  int agree = 0;
  for (const auto& [albedo, observed] : pairs) {
    const Eigen::Vector3d predicted = gain.cwiseProduct(albedo.cast<double>());
    const Eigen::Vector3d o = observed.cast<double>();
    const double norm_sq = predicted.squaredNorm();
    if (norm_sq < 1e-12 || o.norm() < 1e-3) continue;  // black: no colour to compare
    const double brightness = predicted.dot(o) / norm_sq;
    agree += (o - brightness * predicted).norm() <= tolerance * o.norm();
  }
  return static_cast<double>(agree) / static_cast<double>(pairs.size());
}

// Fills lowest and below_table of `candidate`, then, for a pose those do not reject, coverage,
// agreement, colour and views from the depth maps and images (at most max_verification_views of
// them, evenly spread; at most max_verification_samples surface samples, evenly taken).
void Verify(const ShapeModel& model, const ShapeEvidence& evidence, const ShapeDetectorOptions& options, Candidate* candidate,
            bool must_rest_on_table = true) {
  const std::vector<Eigen::Vector3d>& samples = model.surface.points_;
  const std::vector<Eigen::Vector3d>& normals = model.surface.normals_;
  const Rigid3d& pose = candidate->world_from_object;
  const std::size_t stride = std::max<std::size_t>(1, samples.size() / static_cast<std::size_t>(options.max_verification_samples) + 1);
  std::vector<Eigen::Vector3d> points, facing;
  std::vector<Eigen::Vector3f> albedo;
  int num_below = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < samples.size(); i += stride) {
    points.push_back(pose * samples[i]);
    facing.push_back(pose.rotation * normals[i]);
    albedo.push_back(model.colors[i]);
    const double height = TableHeight(evidence.table_plane, points.back());
    num_below += height < -options.depth_tolerance_m;
    lowest = std::min(lowest, height);
  }
  candidate->lowest = lowest;
  candidate->below_table = points.empty() ? 1.0 : static_cast<double>(num_below) / static_cast<double>(points.size());
  if (must_rest_on_table && (candidate->lowest > options.max_lift_m || candidate->below_table > options.max_below_table)) {
    return;  // rejected anyway
  }
  // Per sample: seen (faces a camera whose depth map has a value there) and confirmed (agrees).
  std::vector<char> seen(points.size(), 0), confirmed(points.size(), 0);
  std::vector<std::pair<Eigen::Vector3f, Eigen::Vector3f>> colour_pairs;  // (albedo, observed), RGB
  long agree = 0, seen_through = 0;
  int views = 0;
  const std::size_t num_views = evidence.views.size();
  const std::size_t used = std::min<std::size_t>(num_views, static_cast<std::size_t>(options.max_verification_views));
  for (std::size_t u = 0; u < used; ++u) {
    const DepthView& view = evidence.views[u * num_views / used];
    const Rigid3d camera_from_world = view.world_from_camera.Inverse();
    const Eigen::Vector3d centre = view.world_from_camera.translation;
    int view_agree = 0, view_seen = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d ray = centre - points[i];
      // Grazing samples are left out: the depth at a silhouette is the background's as often as not.
      if (facing[i].dot(ray) < 0.3 * ray.norm()) continue;
      const Eigen::Vector3d p = camera_from_world * points[i];
      if (p.z() <= 0) continue;
      const Eigen::Vector2d pixel = view.camera.Project(p);
      if (!view.camera.InImage(pixel)) continue;
      const float observed = view.map.depth.at<float>(static_cast<int>(std::lround(pixel.y())), static_cast<int>(std::lround(pixel.x())));
      const double tolerance = std::max(options.depth_tolerance_m, options.depth_tolerance_share * p.z());
      // No depth, or a nearer surface in front of the sample (a neighbour hides it): no evidence.
      if (observed <= 0 || observed < p.z() - options.see_through_factor * tolerance) continue;
      ++view_seen;
      seen[i] = 1;
      if (std::abs(observed - p.z()) <= tolerance) {
        ++view_agree;
        confirmed[i] = 1;
        if (!view.image.empty()) {
          const cv::Vec3b bgr = view.image.at<cv::Vec3b>(static_cast<int>(std::lround(pixel.y())), static_cast<int>(std::lround(pixel.x())));
          colour_pairs.push_back({albedo[i], Eigen::Vector3f(bgr[2], bgr[1], bgr[0]) / 255.0f});
        }
      } else if (observed > p.z() + options.see_through_factor * tolerance) {
        ++seen_through;  // (between the two: noise or a bled rim, neither for nor against)
      }
    }
    agree += view_agree;
    if (view_agree >= 20 && view_agree >= 0.3 * view_seen) ++views;
  }
  const long num_seen = std::count(seen.begin(), seen.end(), 1);
  const long num_confirmed = std::count(confirmed.begin(), confirmed.end(), 1);
  candidate->coverage = num_seen > 0 ? static_cast<double>(num_confirmed) / static_cast<double>(num_seen) : 0.0;
  candidate->agreement = agree + seen_through > 0 ? static_cast<double>(agree) / static_cast<double>(agree + seen_through) : 0.0;
  candidate->views = views;
  candidate->colour = ColourAgreement(colour_pairs, options.colour_tolerance, options.max_white_balance_gain);
}

// The poses to refine: strongest first, at most `per_place` within `radius` of a stronger kept
// pose's model centre (a place), none below `min_share` of its place's strongest, at most
// `max_total`. A cluster of several touching objects gives the largest surfaces the most votes
// (a small box matches a big box's face anywhere); per place, the small object's own pose still
// gets its turn.
std::vector<PosePeak> SelectByPlace(const std::vector<PosePeak>& peaks, const Eigen::Vector3d& centre, double radius,
                                    int per_place, double min_share, int max_total) {
  struct Place {
    Eigen::Vector3d at;
    double best_votes;
    int kept;
  };
  std::vector<Place> places;
  std::vector<PosePeak> kept;
  for (const PosePeak& peak : peaks) {
    if (static_cast<int>(kept.size()) >= max_total) break;
    const Eigen::Vector3d at = peak.scene_from_model * centre;
    Place* nearest = nullptr;
    for (Place& place : places) {
      if ((place.at - at).norm() <= radius && (nearest == nullptr || (place.at - at).norm() < (nearest->at - at).norm())) {
        nearest = &place;
      }
    }
    if (nearest == nullptr) {
      places.push_back({at, peak.votes, 1});
    } else {
      if (nearest->kept >= per_place || peak.votes < min_share * nearest->best_votes) continue;
      ++nearest->kept;
    }
    kept.push_back(peak);
  }
  return kept;
}

bool Accepted(const Candidate& c, const ShapeDetectorOptions& options) {
  return c.coverage >= options.min_coverage && c.agreement >= options.min_agreement && c.Score() >= options.min_score &&
         c.below_table <= options.max_below_table && c.colour >= options.min_colour_agreement && c.lowest <= options.max_lift_m &&
         c.clutter <= options.max_clutter && c.explained >= options.min_cluster_points;
}

// ICP from `start` on the cluster points near it, then how well the pose explains them.
Candidate RefinePose(const ShapeModel& shape, int model, const open3d::geometry::PointCloud& cluster, int cluster_index,
                     const Rigid3d& start, const ShapeDetectorOptions& options) {
  Candidate c;
  c.model = model;
  c.cluster = cluster_index;
  const double reach = 0.5 * shape.pairs->Diameter() + options.icp_distance_m + options.clutter_margin_m;
  const open3d::geometry::PointCloud near = Crop(cluster, start * shape.box.center(), reach);
  // ICP needs far fewer points than the verification: at most max_icp_points, evenly taken.
  const std::size_t stride = near.points_.size() / static_cast<std::size_t>(options.max_icp_points) + 1;
  c.world_from_object = RefineByIcp(stride > 1 ? *near.UniformDownSample(stride) : near, shape, start, options);
  ExplainPoints(shape, near, &c);
  return c;
}

bool ExplainsItsNeighbourhood(const Candidate& c, const ShapeDetectorOptions& options) {
  return c.clutter <= options.max_clutter && c.explained >= options.min_cluster_points;
}

// `pose` turned by `angle` about the model's box axis `axis` through the box centre.
Rigid3d TurnedAbout(const Rigid3d& pose, const Eigen::Vector3d& centre, int axis, double angle) {
  const Rigid3d turn(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis))), Eigen::Vector3d::Zero());
  const Rigid3d to_centre(Eigen::Quaterniond::Identity(), centre);
  return pose * to_centre * turn * to_centre.Inverse();
}

// The texture's turn: an object whose shape repeats under a turn about one of its axes (a
// labelled can about its axis; a box by 180 deg) is placed by point pairs and ICP at any of
// those turns, and only the colours tell them apart. Tries turns of 30 deg about each box axis
// and then 10 and 5 deg either side of the best, each refined by ICP and verified in every view
// at once; keeps the best-scoring accepted one (`c` itself when no turn beats it).
Candidate BestTurn(const ShapeModel& shape, const open3d::geometry::PointCloud& cluster, const ShapeEvidence& evidence,
                   const ShapeDetectorOptions& options, const Candidate& c) {
  struct Turn {
    int axis;
    double angle;
  };
  const Eigen::Vector3d centre = shape.box.center();
  const auto evaluate = [&](const std::vector<Turn>& turns, const Rigid3d& from) {
    std::vector<Candidate> tried(turns.size());
    tbb::parallel_for(std::size_t{0}, turns.size(), [&](std::size_t k) {
      tried[k] = RefinePose(shape, c.model, cluster, c.cluster, TurnedAbout(from, centre, turns[k].axis, turns[k].angle), options);
      if (ExplainsItsNeighbourhood(tried[k], options)) Verify(shape, evidence, options, &tried[k]);
    });
    int best = -1;
    for (std::size_t k = 0; k < tried.size(); ++k) {
      if (Accepted(tried[k], options) && (best < 0 || tried[k].Score() > tried[best].Score())) best = static_cast<int>(k);
    }
    return std::make_pair(best, tried);
  };
  std::vector<Turn> coarse;
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 1; k < 12; ++k) coarse.push_back({axis, k * std::numbers::pi / 6});
  }
  const auto [best_coarse, coarse_tried] = evaluate(coarse, c.world_from_object);
  Candidate best = c;
  int axis = 2;  // the fine turns about the axis of the best coarse turn (z when none won)
  if (best_coarse >= 0 && coarse_tried[best_coarse].Score() > best.Score()) {
    best = coarse_tried[best_coarse];
    axis = coarse[best_coarse].axis;
  }
  std::vector<Turn> fine;
  for (const double degrees : {-10.0, -5.0, 5.0, 10.0}) fine.push_back({axis, degrees * std::numbers::pi / 180});
  const auto [best_fine, fine_tried] = evaluate(fine, best.world_from_object);
  if (best_fine >= 0 && fine_tried[best_fine].Score() > best.Score()) best = fine_tried[best_fine];
  return best;
}

open3d::geometry::PointCloud ToOpen3d(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals) {
  open3d::geometry::PointCloud cloud;
  cloud.points_.reserve(points.size());
  cloud.normals_.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.points_.push_back(points[i].cast<double>());
    cloud.normals_.push_back(normals[i].cast<double>());
  }
  return cloud;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(ShapeDetectorOptions, point_pairs, min_height_m, point_spacing_m, cluster_gap_m, min_cluster_points,
                        min_height_share, poses_per_object, max_places, min_vote_share, icp_distance_m, icp_iterations, depth_tolerance_m, depth_tolerance_share, see_through_factor, min_coverage, min_agreement, min_score,
                        max_below_table, min_colour_agreement, colour_tolerance, max_white_balance_gain, max_lift_m, max_clutter, clutter_margin_m, max_icp_points, max_verification_views, max_verification_samples, max_overlap, search_turns)

bool ShapeDetectorOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("point_pairs", point_pairs)
      .AtLeast("min_height_m", min_height_m, 0.0)
      .Greater("point_spacing_m", point_spacing_m, 0.0)
      .Greater("cluster_gap_m", cluster_gap_m, 0.0)
      .AtLeast("min_cluster_points", min_cluster_points, 10)
      .InOpenClosed("min_height_share", min_height_share, 0.0, 1.0)
      .InRange("poses_per_object", poses_per_object, 1, 100)
      .InRange("max_places", max_places, 1, 100)
      .InRange("min_vote_share", min_vote_share, 0.0, 1.0)
      .Greater("icp_distance_m", icp_distance_m, 0.0)
      .AtLeast("icp_iterations", icp_iterations, 1)
      .Greater("depth_tolerance_m", depth_tolerance_m, 0.0)
      .AtLeast("depth_tolerance_share", depth_tolerance_share, 0.0)
      .AtLeast("see_through_factor", see_through_factor, 1.0)
      .InOpenClosed("min_coverage", min_coverage, 0.0, 1.0)
      .InOpenClosed("min_agreement", min_agreement, 0.0, 1.0)
      .InRange("min_score", min_score, 0.0, 1.0)
      .InOpenClosed("max_below_table", max_below_table, 0.0, 1.0)
      .InOpenClosed("min_colour_agreement", min_colour_agreement, 0.0, 1.0)
      .Greater("colour_tolerance", colour_tolerance, 0.0)
      .AtLeast("max_white_balance_gain", max_white_balance_gain, 1.0)
      .AtLeast("max_lift_m", max_lift_m, 0.0)
      .InOpenClosed("max_clutter", max_clutter, 0.0, 1.0)
      .AtLeast("clutter_margin_m", clutter_margin_m, 0.0)
      .AtLeast("max_icp_points", max_icp_points, 10)
      .AtLeast("max_verification_views", max_verification_views, 1)
      .AtLeast("max_verification_samples", max_verification_samples, 100)
      .InRange("max_overlap", max_overlap, 0.0, 1.0);
}

std::string ShapeDetectionResult::BriefReport() const {
  std::ostringstream out;
  out << objects.size() << " objects by shape (" << num_object_points << " object points, " << num_clusters << " clusters, "
      << num_matched << " matched, " << num_verified << " poses verified; matching " << matching_s << " s, ICP and verification "
      << refinement_s << " s)";
  return out.str();
}

ShapeDetectionResult DetectObjectsByShape(const ShapeEvidence& evidence, const std::vector<ObjectModel>& models,
                                          const ShapeDetectorOptions& options, const std::vector<FusedObject>& known) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  ShapeDetectionResult result;
  if (!evidence.Usable() || models.empty()) {
    result.confirmed_known = known;
    return result;
  }
  Timer timer;

  std::vector<ShapeModel> shapes(models.size());
  double tallest = 0;
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t m) {
    ShapeModel& shape = shapes[m];
    shape.model = &models[m];
    shape.pairs = std::make_unique<PointPairModel>(models[m], options.point_pairs);
    Rng rng(m + 1);
    const SurfaceSamples samples = SampleSurface(models[m].mesh, options.point_spacing_m, rng);
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      shape.surface.points_.push_back(samples.points[i].cast<double>());
      shape.surface.normals_.push_back(samples.normals[i].cast<double>());
    }
    shape.colors = samples.colors;
    shape.box = models[m].mesh.BoundingBox();
    // The nearest-sample grid: each sample claims the cells within the ICP distance that no
    // nearer sample claims (exact within that band).
    const double icp_cell = 0.5 * options.point_spacing_m;
    shape.icp_grid = CellGrid(shape.box, options.icp_distance_m + icp_cell, icp_cell);
    shape.nearest_sample.assign(shape.icp_grid.NumCells(), -1);
    std::vector<float> nearest_sq(shape.nearest_sample.size(), std::numeric_limits<float>::infinity());
    const int reach = static_cast<int>(std::ceil(options.icp_distance_m / icp_cell));
    const float max_sq = static_cast<float>(options.icp_distance_m * options.icp_distance_m);
    const Eigen::Vector3i& icp_size = shape.icp_grid.size;
    for (std::size_t i = 0; i < shape.surface.points_.size(); ++i) {
      const Eigen::Vector3d& p = shape.surface.points_[i];
      const Eigen::Vector3i c = shape.icp_grid.CellOf(p);
      for (int z = std::max(0, c.z() - reach); z <= std::min(icp_size.z() - 1, c.z() + reach); ++z) {
        for (int y = std::max(0, c.y() - reach); y <= std::min(icp_size.y() - 1, c.y() + reach); ++y) {
          for (int x = std::max(0, c.x() - reach); x <= std::min(icp_size.x() - 1, c.x() + reach); ++x) {
            const Eigen::Vector3i cell(x, y, z);
            const float d_sq = static_cast<float>((shape.icp_grid.Centre(cell) - p).squaredNorm());
            const long index = shape.icp_grid.Index(cell);
            if (d_sq <= max_sq && d_sq < nearest_sq[index]) {
              nearest_sq[index] = d_sq;
              shape.nearest_sample[index] = static_cast<int>(i);
            }
          }
        }
      }
    }
    shape.near_grid = CellGrid(shape.box, options.clutter_margin_m + options.depth_tolerance_m, options.depth_tolerance_m);
    shape.near_surface.assign(shape.near_grid.NumCells(), 0);
    for (const Eigen::Vector3d& p : shape.surface.points_) {
      const Eigen::Vector3i c = shape.near_grid.CellOf(p);
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const long index = shape.near_grid.Index(c + Eigen::Vector3i(dx, dy, dz));
            if (index >= 0) shape.near_surface[index] = 1;
          }
        }
      }
    }
    const Eigen::Vector3d size = shape.box.sizes();
    shape.min_extent = size.minCoeff();
    shape.max_extent = size.maxCoeff();
  });
  for (const ShapeModel& shape : shapes) tallest = std::max(tallest, shape.max_extent);

  // The known objects the depth maps do not contradict (they may rest on others: no table test).
  std::vector<Candidate> known_checks(known.size());
  tbb::parallel_for(std::size_t{0}, known.size(), [&](std::size_t k) {
    const ObjectModel* model = FindObjectModel(models, known[k].name);
    THROW_CHECK_MSG(model != nullptr, << "no model named " << known[k].name);
    known_checks[k].world_from_object = known[k].world_from_object;
    Verify(shapes[model - models.data()], evidence, options, &known_checks[k], /*must_rest_on_table=*/false);
  });
  for (std::size_t k = 0; k < known.size(); ++k) {
    if (known_checks[k].agreement >= options.min_agreement && known_checks[k].coverage >= options.min_coverage) {
      result.confirmed_known.push_back(known[k]);
    }
  }

  // The object points: above the table, below the tallest model's reach, outside the objects
  // found already, thinned.
  std::vector<std::pair<Rigid3d, Eigen::AlignedBox3d>> taken;  // object_from_world, grown cuboid
  for (const FusedObject& object : result.confirmed_known) {
    const ObjectModel* model = FindObjectModel(models, object.name);
    Eigen::AlignedBox3d box = model->cuboid;
    box.min().array() -= options.clutter_margin_m;
    box.max().array() += options.clutter_margin_m;
    taken.emplace_back(object.world_from_object.Inverse(), box);
  }
  const PointCloud& cloud = *evidence.cloud;
  std::vector<Eigen::Vector3f> above, above_normals;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const double h = TableHeight(evidence.table_plane, p);
    if (h < options.min_height_m || h > tallest + 0.03) continue;
    if (std::any_of(taken.begin(), taken.end(), [&](const auto& t) { return t.second.contains(t.first * p); })) continue;
    above.push_back(cloud.points[i]);
    above_normals.push_back(cloud.normals[i]);
  }
  std::vector<Eigen::Vector3f> points, normals;
  VoxelDownsample(above, above_normals, options.point_spacing_m, &points, &normals);
  result.num_object_points = static_cast<int>(points.size());
  open3d::geometry::PointCloud all;
  all.points_.reserve(points.size());
  for (const Eigen::Vector3f& p : points) all.points_.push_back(p.cast<double>());
  const std::vector<int> labels = all.ClusterDBSCAN(options.cluster_gap_m, 4);
  std::vector<std::vector<int>> clusters;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0) continue;
    if (static_cast<std::size_t>(labels[i]) >= clusters.size()) clusters.resize(labels[i] + 1);
    clusters[labels[i]].push_back(static_cast<int>(i));
  }
  std::erase_if(clusters, [&](const std::vector<int>& c) { return static_cast<int>(c.size()) < options.min_cluster_points; });
  result.num_clusters = static_cast<int>(clusters.size());

  std::vector<Candidate> found;
  std::vector<open3d::geometry::PointCloud> sources(clusters.size());
  for (std::size_t cluster_index = 0; cluster_index < clusters.size(); ++cluster_index) {
    const std::vector<int>& cluster = clusters[cluster_index];
    double top = 0;
    for (int i : cluster) top = std::max(top, TableHeight(evidence.table_plane, points[i].cast<double>()));
    std::vector<int> fitting;
    for (std::size_t m = 0; m < shapes.size(); ++m) {
      if (top >= options.min_height_share * shapes[m].min_extent) fitting.push_back(static_cast<int>(m));
    }
    std::vector<Eigen::Vector3f> cluster_points, cluster_normals;
    for (int i : cluster) {
      cluster_points.push_back(points[i]);
      cluster_normals.push_back(normals[i]);
    }
    sources[cluster_index] = ToOpen3d(cluster_points, cluster_normals);
    const open3d::geometry::PointCloud& source = sources[cluster_index];
    for (const int m : fitting) {
      // Every fitting model's best poses, refined and verified (in parallel over the poses); a
      // cluster larger than the model may hold several objects, so it gets more poses.
      Timer part;
      std::vector<Eigen::Vector3f> sparse, sparse_normals;
      VoxelDownsample(cluster_points, cluster_normals, shapes[m].pairs->Spacing(), &sparse, &sparse_normals);
      const double model_shares = static_cast<double>(sparse.size()) / (0.5 * static_cast<double>(shapes[m].pairs->NumPoints()));
      const int max_poses = options.poses_per_object * std::clamp(static_cast<int>(std::ceil(model_shares)), 1, options.max_places);
      const std::vector<PosePeak> peaks =
          SelectByPlace(shapes[m].pairs->Match(sparse, sparse_normals, std::numeric_limits<int>::max()), shapes[m].box.center(),
                        0.5 * shapes[m].pairs->Diameter(), options.poses_per_object, options.min_vote_share, max_poses);
      result.matching_s += part.ElapsedSeconds();
      ++result.num_matched;
      std::vector<Candidate> refined(peaks.size());
      part.Restart();
      tbb::parallel_for(std::size_t{0}, peaks.size(), [&](std::size_t k) {
        refined[k] = RefinePose(shapes[m], m, source, static_cast<int>(cluster_index), peaks[k].scene_from_model, options);
      });
      // The depth maps only for a pose that explains its neighbourhood (the cheap tests first),
      // and once for the peaks that ICP took to the same pose (within 2 mm and 2 deg).
      std::vector<Candidate> verified;
      const Eigen::Vector3d centre = shapes[m].box.center();
      const bool symmetric = shapes[m].model->symmetry == Symmetry::kCylindrical;
      for (const Candidate& c : refined) {
        if (!ExplainsItsNeighbourhood(c, options)) continue;
        const bool repeated = std::any_of(verified.begin(), verified.end(), [&](const Candidate& v) {
          return (v.world_from_object * centre - c.world_from_object * centre).norm() < 0.002 &&
                 RotationDistanceDeg(v.world_from_object, c.world_from_object, symmetric) < 2.0;
        });
        if (!repeated) verified.push_back(c);
      }
      tbb::parallel_for(std::size_t{0}, verified.size(), [&](std::size_t k) { Verify(shapes[m], evidence, options, &verified[k]); });
      result.refinement_s += part.ElapsedSeconds();
      result.num_verified += static_cast<int>(verified.size());
      for (const Candidate& c : verified) {
        if (Accepted(c, options)) found.push_back(c);
      }
    }
  }

  // Best score first; a solid overlapping a better one's is dropped.
  std::stable_sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) { return a.Score() > b.Score(); });
  std::vector<Primitive> kept;
  for (const Candidate& candidate : found) {
    const Primitive solid = shapes[candidate.model].model->CuboidSolid(candidate.world_from_object);
    if (OverlapsAny(solid, kept, options.max_overlap)) continue;
    Timer part;
    const Candidate c = options.search_turns && shapes[candidate.model].model->symmetry == Symmetry::kNone
                            ? BestTurn(shapes[candidate.model], sources[candidate.cluster], evidence, options, candidate)
                            : candidate;
    result.refinement_s += part.ElapsedSeconds();
    kept.push_back(shapes[c.model].model->CuboidSolid(c.world_from_object));
    FusedObject object;
    object.name = shapes[c.model].model->name;
    object.world_from_object = c.world_from_object;
    object.score = c.Score();
    object.views = c.views;
    object.source = "shape";
    result.objects.push_back(object);
  }
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
