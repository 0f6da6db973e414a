#include "mvf/grasp/grasp_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>

#include <tbb/parallel_for.h>

#include "mvf/grasp/collision_scene.h"
#include "mvf/integration/integration.h"
#include "mvf/render/render_scene.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/random.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(GraspOptions, gripper, friction_coefficient, clearance_m, min_clearance_m,
                        max_approach_elevation_deg, table_clearance_m, pad_samples,
                        contact_tolerance_m, mesh_samples, approach_directions, primitive_sigma_m, primitive_sigma_deg,
                        object_sigma_m, object_sigma_deg, robustness_samples, min_robustness, min_quality, evaluated_grasps, max_grasps,
                        occupancy_resolution_m, min_cell_points, halo_m, min_seen_points, seen_contact_radius_m, seed)

bool GraspOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Part("gripper", gripper)
      .InOpenClosed("friction_coefficient", friction_coefficient, 0.0, 2.0)
      .InOpenClosed("clearance_m", clearance_m, 0.0, 0.05)
      .InOpenClosed("min_clearance_m", min_clearance_m, 0.0, clearance_m)
      .InRange("max_approach_elevation_deg", max_approach_elevation_deg, 0.0, 60.0)
      .InRange("table_clearance_m", table_clearance_m, 0.0, 0.05)
      .InRange("pad_samples", pad_samples, 2, 16)
      .InOpenClosed("contact_tolerance_m", contact_tolerance_m, 0.0, 0.01)
      .InRange("mesh_samples", mesh_samples, 10, 10000)
      .InRange("approach_directions", approach_directions, 2, 64)
      .InRange("primitive_sigma_m", primitive_sigma_m, 0.0, 0.05)
      .InRange("primitive_sigma_deg", primitive_sigma_deg, 0.0, 20.0)
      .InRange("object_sigma_m", object_sigma_m, 0.0, 0.05)
      .InRange("object_sigma_deg", object_sigma_deg, 0.0, 20.0)
      .InRange("robustness_samples", robustness_samples, 1, 256)
      .InRange("min_robustness", min_robustness, 0.0, 1.0)
      .InRange("min_quality", min_quality, 0.0, 1.0)
      .InRange("evaluated_grasps", evaluated_grasps, 1, 1000)
      .InRange("max_grasps", max_grasps, 1, evaluated_grasps)
      .InOpenClosed("occupancy_resolution_m", occupancy_resolution_m, 0.002, 0.1)
      .InRange("min_cell_points", min_cell_points, 1, 1000)
      .InRange("halo_m", halo_m, 0.0, 0.05)
      .InRange("min_seen_points", min_seen_points, 1, 1000)
      .InRange("seen_contact_radius_m", seen_contact_radius_m, 0.0, 0.05);
}

std::size_t GraspPlan::NumGrasps() const {
  std::size_t n = 0;
  for (const ObjectGrasps& object : objects) n += object.grasps.size();
  return n;
}

std::string GraspPlan::BriefReport() const {
  std::string without;
  int grasped = 0;
  for (const ObjectGrasps& object : objects) {
    if (!object.grasps.empty()) {
      ++grasped;
    } else {
      without += (without.empty() ? "" : ", ") + object.object;
    }
  }
  std::string text = std::to_string(NumGrasps()) + " grasps for " + std::to_string(grasped) + " of " +
                     std::to_string(objects.size()) + " objects";
  if (!without.empty()) text += " (none for " + without + ")";
  return text;
}

Eigen::Vector3d SceneUp(const SceneModel& model, const std::optional<Eigen::Vector3d>& gravity) {
  if (model.table_plane) return model.table_plane->head<3>().normalized();
  if (gravity) return -gravity->normalized();
  return Eigen::Vector3d::UnitZ();
}

namespace {

constexpr double kTipClearance = 0.003;   // fingertips stop this short of an object's far face
constexpr double kSamePosition = 0.005;   // candidates this close (and kSameAngle) are one grasp
const double kSameAngle = 10.0 * M_PI / 180.0;

// An object to grasp: its surface for the closing's rays and its collision body, in its own frame.
struct Target {
  std::string name, kind;
  int index = 0;
  Rigid3d world_from_target;
  std::unique_ptr<RenderScene> surface;  // the mesh in the target's frame
  int body = -1;                         // in the CollisionScene, at world_from_target
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();  // target frame
  double radius = 0;                     // of its vertices about the centre of mass
  std::vector<Eigen::Quaterniond> symmetries;  // target-frame rotations that map it onto itself
  double sigma_m = 0, sigma_rad = 0;
  std::vector<Eigen::Vector3d> seen;  // a primitive's object's surface in the cloud, world frame (GraspCloud)
};

struct Candidate {
  Rigid3d target_from_gripper;
  double opening = 0;
};

// The gripper's frame at `tcp` with z along `approach` and y along `closing` (made orthogonal).
Rigid3d GripperPose(const Eigen::Vector3d& tcp, const Eigen::Vector3d& approach, const Eigen::Vector3d& closing) {
  const Eigen::Vector3d z = approach.normalized();
  const Eigen::Vector3d y = (closing - closing.dot(z) * z).normalized();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return Rigid3d(Eigen::Quaterniond(r), tcp);
}

// The finger's reach past the near face into an object `depth` deep along the approach: the
// whole pad where it fits (the palm kept clear of the face), three quarters and half of it;
// without the tips reaching the far face.
std::vector<double> Reaches(double depth, double finger_length, double palm_clearance) {
  std::vector<double> reaches;
  for (const double share : {1.0, 0.75, 0.5}) {
    const double reach = std::min({share * finger_length, finger_length - palm_clearance, depth - kTipClearance});
    if (reach < 0.25 * finger_length) continue;
    if (reaches.empty() || std::abs(reaches.back() - reach) > 0.002) reaches.push_back(reach);
  }
  return reaches;
}

// Where the fingers go along a face with `slack` metres either side of its middle: the middle, and
// where there is room, half-way out and at the ends (a grasp near an object's top can keep the
// palm above its lower neighbours).
std::vector<double> Offsets(double slack) {
  if (slack <= 0.01) return {0.0};
  return {0.0, -0.5 * slack, 0.5 * slack, -slack, slack};
}

class CandidateList {
 public:
  explicit CandidateList(const GraspOptions& options) : options_(options) {}
  // A grasp across `width`: kept when the object fits between the open fingers.
  void Add(const Eigen::Vector3d& tcp, const Eigen::Vector3d& approach, const Eigen::Vector3d& closing, double width) {
    const GripperOptions& g = options_.gripper;
    if (width > g.max_opening_m - 2 * options_.min_clearance_m) return;
    list_.push_back({GripperPose(tcp, approach, closing), std::min(g.max_opening_m, width + 2 * options_.clearance_m)});
  }
  std::vector<Candidate> Take() { return std::move(list_); }

 private:
  const GraspOptions& options_;
  std::vector<Candidate> list_;
};

std::vector<Candidate> CuboidCandidates(const Eigen::Vector3d& size, const GraspOptions& options) {
  const GripperOptions& g = options.gripper;
  CandidateList list(options);
  const Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  for (int a = 0; a < 3; ++a) {  // the closing axis
    for (int b = 0; b < 3; ++b) {  // the approach axis
      if (b == a) continue;
      const int c = 3 - a - b;
      const std::vector<double> offsets = Offsets(0.5 * (size[c] - g.finger_width_m) - kTipClearance);
      for (const double sign : {1.0, -1.0}) {
        for (const double reach : Reaches(size[b], g.finger_length_m, options.clearance_m)) {
          const double along_b = sign * (0.5 * size[b] - (reach - 0.5 * g.finger_length_m));
          for (const double offset : offsets) {
            list.Add(along_b * axes.col(b) + offset * axes.col(c), -sign * axes.col(b), axes.col(a), size[a]);
          }
        }
      }
    }
  }
  return list.Take();
}

// The directions around `axis` (unit) at `count` even steps from `first` (perpendicular to it),
// and first of all the one most straight down (against `up`, the world's up in the same frame)
// where that is not along the axis: a robot's preferred approach.
std::vector<Eigen::Vector3d> AroundAxis(const Eigen::Vector3d& axis, const Eigen::Vector3d& first, int count,
                                        const Eigen::Vector3d& up) {
  std::vector<Eigen::Vector3d> directions;
  const Eigen::Vector3d down = -up - (-up).dot(axis) * axis;
  if (down.norm() > 0.1) directions.push_back(down.normalized());
  const Eigen::Vector3d second = axis.cross(first);
  for (int k = 0; k < count; ++k) {
    const double angle = 2 * M_PI * k / count;
    directions.push_back(std::cos(angle) * first + std::sin(angle) * second);
  }
  return directions;
}

std::vector<Candidate> CylinderCandidates(double radius, double height, const Eigen::Vector3d& up,
                                          const GraspOptions& options) {
  const GripperOptions& g = options.gripper;
  CandidateList list(options);
  const int around = options.approach_directions * 3 / 2;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const std::vector<double> heights = Offsets(0.5 * (height - g.finger_width_m) - kTipClearance);
  for (const Eigen::Vector3d& inward : AroundAxis(axis, Eigen::Vector3d::UnitX(), around, up)) {
    const Eigen::Vector3d radial = -inward;
    // Side grasps across the diameter, the palm clear of the side.
    const double tcp_radial = std::max(0.0, radius + options.clearance_m - 0.5 * g.finger_length_m);
    for (const double z : heights) list.Add(tcp_radial * radial + z * axis, -radial, axis.cross(radial), 2 * radius);
    // Across the height, from the side (a short cylinder, or one lying down).
    for (const double reach : Reaches(2 * radius, g.finger_length_m, options.clearance_m)) {
      list.Add((radius - (reach - 0.5 * g.finger_length_m)) * radial, -radial, axis, height);
    }
  }
  // Across the diameter from either end.
  const int turns = std::max(2, around / 2);
  for (const double sign : {1.0, -1.0}) {
    for (const double reach : Reaches(height, g.finger_length_m, options.clearance_m)) {
      const double along = sign * (0.5 * height - (reach - 0.5 * g.finger_length_m));
      for (int k = 0; k < turns; ++k) {
        const double phi = M_PI * k / turns;
        list.Add(along * axis, -sign * axis, Eigen::Vector3d(std::cos(phi), std::sin(phi), 0), 2 * radius);
      }
    }
  }
  return list.Take();
}

double MeshArea(const TriangleMesh& mesh) {
  double area = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

// Antipodal pairs of the mesh's surface: a sample point, and where the ray into the surface along
// its normal leaves it again with a normal within the friction cone.
std::vector<Candidate> MeshCandidates(const Target& target, const TriangleMesh& mesh, const Eigen::Vector3d& up,
                                      const GraspOptions& options) {
  const GripperOptions& g = options.gripper;
  const double area = MeshArea(mesh);
  if (area <= 0) return {};
  Rng rng(Rng::DeriveSeed(options.seed, static_cast<std::uint64_t>(target.index) + 1000));
  const SurfaceSamples samples = SampleSurface(mesh, std::sqrt(area / options.mesh_samples), rng);
  const double cos_cone = std::cos(std::atan(options.friction_coefficient));
  struct Pair {
    Eigen::Vector3d centre, closing;
    double width;
  };
  std::vector<Pair> pairs;
  // Into the surface along the normal, and tilted by half the cone towards four sides (the chords
  // of a round object above and beside its widest line).
  const double tilt = 0.5 * std::atan(options.friction_coefficient);
  for (std::size_t i = 0; i < samples.points.size(); ++i) {
    const Eigen::Vector3d n = samples.normals[i].cast<double>().normalized();
    const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    std::vector<Eigen::Vector3d> lines = {n};
    for (const Eigen::Vector3d& side : {t1, t2, Eigen::Vector3d(-t1), Eigen::Vector3d(-t2)}) {
      lines.push_back(std::cos(tilt) * n + std::sin(tilt) * side);
    }
    for (const Eigen::Vector3d& line : lines) {
      const std::optional<RenderScene::Hit> hit = target.surface->Intersect(
          samples.points[i], -line.cast<float>(), 1e-4f, static_cast<float>(g.max_opening_m));
      if (!hit) continue;
      if (std::abs(hit->geometric_normal.cast<double>().normalized().dot(line)) < cos_cone) continue;
      const Eigen::Vector3d p = samples.points[i].cast<double>();
      pairs.push_back({p - 0.5 * static_cast<double>(hit->distance) * line, line, static_cast<double>(hit->distance)});
    }
  }
  // At most 128 pairs, spread over the list (the samples come in triangle order).
  constexpr std::size_t kMaxPairs = 128;
  std::vector<Pair> chosen;
  for (std::size_t k = 0; k < std::min(kMaxPairs, pairs.size()); ++k) {
    chosen.push_back(pairs[k * pairs.size() / std::min(kMaxPairs, pairs.size())]);
  }
  // The surface's points that could meet the palm: the samples and the vertices (at most 2000).
  std::vector<Eigen::Vector3d> surface;
  for (const Eigen::Vector3f& p : samples.points) surface.push_back(p.cast<double>());
  const std::size_t stride = mesh.vertices.size() / 2000 + 1;
  for (std::size_t v = 0; v < mesh.vertices.size(); v += stride) surface.push_back(mesh.vertices[v].cast<double>());
  CandidateList list(options);
  for (const Pair& pair : chosen) {
    for (const Eigen::Vector3d& approach :
         AroundAxis(pair.closing, pair.closing.unitOrthogonal(), options.approach_directions, up)) {
      const Eigen::Vector3d side = pair.closing.cross(approach);
      // Back along the approach until the palm clears the surface in front of it; the contacts
      // must stay on the pads (within 0.45 of their length ahead of their centres).
      double nearest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& p : surface) {
        const Eigen::Vector3d d = p - pair.centre;
        if (std::abs(d.dot(side)) > 0.5 * g.palm_size_x_m || std::abs(d.dot(pair.closing)) > 0.5 * g.palm_size_y_m) continue;
        nearest = std::min(nearest, d.dot(approach));
      }
      const double back = std::max(0.0, options.clearance_m - 0.5 * g.finger_length_m - nearest);
      // The contacts where the palm first clears, and a quarter of the pads nearer the tips (the
      // tips further from what lies beyond the object).
      for (const double shift : {back, back + 0.25 * g.finger_length_m}) {
        if (shift > 0.45 * g.finger_length_m) continue;
        list.Add(pair.centre - shift * approach, approach, pair.closing, pair.width);
      }
    }
  }
  return list.Take();
}

// How the fingers close from `opening` on the target, the gripper at `target_from_gripper`.
struct Closing {
  double width = 0, antipodality = 0, contact = 0, centre_distance = 0, quality = 0;
  std::array<Eigen::Vector3d, 2> contacts;  // each finger's touching pad points' mean, target frame
};
std::optional<Closing> Close(const Target& target, const Rigid3d& target_from_gripper, double opening,
                             const GraspOptions& options) {
  const GripperOptions& g = options.gripper;
  const int n = options.pad_samples;
  const double cos_cone = std::cos(std::atan(options.friction_coefficient));
  const Eigen::Matrix3d r = target_from_gripper.RotationMatrix();
  double stop[2];
  double cos_normal[2];
  int touching[2];
  Eigen::Vector3d contact_sum = Eigen::Vector3d::Zero();
  int contact_count = 0;
  std::array<Eigen::Vector3d, 2> contacts;
  std::vector<double> t(static_cast<std::size_t>(n * n));
  std::vector<Eigen::Vector3d> normal(t.size()), point(t.size());
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;  // the left finger at +y closes along -y
    const Eigen::Vector3f direction = (-s * r.col(1)).cast<float>();
    double first = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const std::size_t k = static_cast<std::size_t>(i * n + j);
        const Eigen::Vector3d pad(0.9 * g.finger_width_m * (i / (n - 1.0) - 0.5), s * 0.5 * opening,
                                  0.9 * g.finger_length_m * (j / (n - 1.0) - 0.5));
        const Eigen::Vector3d origin = target_from_gripper * pad;
        const std::optional<RenderScene::Hit> hit =
            target.surface->Intersect(origin.cast<float>(), direction, 0.0f, static_cast<float>(opening));
        t[k] = hit ? hit->distance : std::numeric_limits<double>::infinity();
        if (!hit) continue;
        normal[k] = hit->geometric_normal.cast<double>().normalized();
        point[k] = origin + t[k] * direction.cast<double>();
        first = std::min(first, t[k]);
      }
    }
    if (!std::isfinite(first)) return std::nullopt;
    stop[side] = first;
    Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
    Eigen::Vector3d side_sum = Eigen::Vector3d::Zero();
    touching[side] = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] > first + options.contact_tolerance_m) continue;
      // Facing the finger, whichever way the mesh winds.
      mean_normal += normal[k].dot(direction.cast<double>()) < 0 ? normal[k] : -normal[k];
      side_sum += point[k];
      contact_sum += point[k];
      ++contact_count;
      ++touching[side];
    }
    contacts[side] = side_sum / touching[side];
    cos_normal[side] = -mean_normal.normalized().dot(direction.cast<double>());
    if (cos_normal[side] < cos_cone) return std::nullopt;
  }
  Closing closing;
  closing.contacts = contacts;
  closing.width = opening - stop[0] - stop[1];
  if (closing.width < 0.001) return std::nullopt;
  closing.antipodality = (std::min(cos_normal[0], cos_normal[1]) - cos_cone) / (1 - cos_cone);
  closing.contact = static_cast<double>(std::min(touching[0], touching[1])) / static_cast<double>(n * n);
  const Eigen::Vector3d centre = contact_sum / contact_count;
  const Eigen::Vector3d offset = target.centre_of_mass - centre;
  closing.centre_distance = (offset - offset.dot(r.col(1)) * r.col(1)).norm();
  closing.quality = closing.antipodality * closing.contact *
                    std::max(0.0, 1.0 - closing.centre_distance / std::max(target.radius, 1e-3));
  return closing;
}

// The gripper's boxes at the grasp, swept back along the approach to the pre-grasp pose.
std::array<GripperBox, 3> SweptBoxes(const GripperOptions& gripper, double opening) {
  std::array<GripperBox, 3> boxes = GripperBoxes(gripper, opening);
  for (GripperBox& box : boxes) {
    box.centre.z() -= 0.5 * gripper.approach_distance_m;
    box.size.z() += gripper.approach_distance_m;
  }
  return boxes;
}

Rigid3d BoxPose(const Rigid3d& world_from_gripper, const GripperBox& box) {
  return Rigid3d(world_from_gripper.rotation, world_from_gripper * box.centre);
}

// The same grasp up to the target's symmetries and the gripper's half turn about its approach.
bool SameGrasp(const Target& target, const Rigid3d& a, const Rigid3d& b) {
  static const Eigen::Quaterniond kHalfTurn(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  for (const Eigen::Quaterniond& s : target.symmetries) {
    const Eigen::Vector3d moved = s * b.translation;
    if ((moved - a.translation).norm() > kSamePosition) continue;
    for (const Eigen::Quaterniond& turn : {Eigen::Quaterniond::Identity(), kHalfTurn}) {
      if (a.rotation.angularDistance(s * b.rotation * turn) <= kSameAngle) return true;
    }
  }
  return false;
}

struct Evaluated {
  Candidate candidate;
  Closing closing;
};

// The ids of the scene's table and unexplained points (-1: none).
struct SceneBodies {
  int table = -1, cloud = -1;
};

// The lowest corner of `boxes` (gripper frame) at `world_from_gripper` above the plane (n, d).
double LowestAbove(const Eigen::Vector4d& plane, const Rigid3d& world_from_gripper, const std::array<GripperBox, 3>& boxes) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const GripperBox& box : boxes) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d sign((corner & 1) ? 0.5 : -0.5, (corner & 2) ? 0.5 : -0.5, (corner & 4) ? 0.5 : -0.5);
      const Eigen::Vector3d p = world_from_gripper * (box.centre + sign.cwiseProduct(box.size));
      lowest = std::min(lowest, plane.head<3>().dot(p) + plane[3]);
    }
  }
  return lowest;
}

// How many of `points` (world frame) lie deeper than `tolerance` inside any of `boxes` (gripper
// frame) at `world_from_gripper`.
int PointsInside(const std::vector<Eigen::Vector3d>& points, const Rigid3d& world_from_gripper,
                 const std::array<GripperBox, 3>& boxes, double tolerance) {
  const Rigid3d gripper_from_world = world_from_gripper.Inverse();
  int inside = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = gripper_from_world * p;
    inside += std::any_of(boxes.begin(), boxes.end(), [&](const GripperBox& box) {
      return ((q - box.centre).cwiseAbs() - 0.5 * box.size).maxCoeff() < -tolerance;
    });
  }
  return inside;
}

ObjectGrasps GraspTarget(const Target& target, std::vector<Candidate> candidates, const CollisionScene& scene,
                         const SceneBodies& bodies, const std::optional<Eigen::Vector4d>& table,
                         const Eigen::Vector3d& world_up, const GraspOptions& options) {
  const GripperOptions& g = options.gripper;
  ObjectGrasps result;
  result.object = target.name;
  result.kind = target.kind;
  result.index = target.index;
  result.candidates = static_cast<int>(candidates.size());
  // Not from under the table; the fingertips clear of it.
  const double max_rise = std::sin(options.max_approach_elevation_deg * M_PI / 180.0);
  std::erase_if(candidates, [&](Candidate& c) {
    const Rigid3d world_from_gripper = target.world_from_target * c.target_from_gripper;
    const Eigen::Vector3d approach = world_from_gripper.rotation * Eigen::Vector3d::UnitZ();
    if (approach.dot(world_up) > max_rise) return true;
    if (!table) return false;
    const double deficit = options.table_clearance_m - LowestAbove(*table, world_from_gripper, GripperBoxes(g, c.opening));
    if (deficit <= 0) return false;
    const double descent = -approach.dot(world_up);  // what moving forward lowers the gripper, per metre
    if (descent < 0.2) return false;  // a side grasp: moving back does not raise it (the collision check decides)
    const double back = deficit / descent;
    if (back > 0.5 * g.finger_length_m) return true;
    c.target_from_gripper = BackAlongApproach(c.target_from_gripper, back);
    return false;
  });
  std::vector<std::optional<Closing>> closings(candidates.size());
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t i) {
    closings[i] = Close(target, candidates[i].target_from_gripper, candidates[i].opening, options);
  });
  // A primitive's contacts on its seen surface (GraspOptions::seen_contact_radius_m).
  const auto seen_contacts = [&](const Closing& c) {
    if (target.kind != "primitive" || target.seen.empty() || options.seen_contact_radius_m <= 0) return true;
    const double radius_sq = options.seen_contact_radius_m * options.seen_contact_radius_m;
    return std::all_of(c.contacts.begin(), c.contacts.end(), [&](const Eigen::Vector3d& contact) {
      const Eigen::Vector3d at = target.world_from_target * contact;
      int near = 0;
      for (const Eigen::Vector3d& p : target.seen) {
        if ((p - at).squaredNorm() <= radius_sq && ++near >= options.min_seen_points) return true;
      }
      return false;
    });
  };
  std::vector<Evaluated> closing;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (closings[i] && closings[i]->quality >= options.min_quality && seen_contacts(*closings[i])) {
      closing.push_back({candidates[i], *closings[i]});
    }
  }
  std::stable_sort(closing.begin(), closing.end(),
                   [](const Evaluated& a, const Evaluated& b) { return a.closing.quality > b.closing.quality; });
  result.closing = static_cast<int>(closing.size());
  // What each one's approach hits first (-1: nothing), and what the fingers would squeeze with the
  // object as they close (anything else between them). Equivalent grasps of a symmetric object
  // differ here (a palm turned into a neighbour), so they are told apart after this.
  std::vector<int> hits(closing.size(), -1);
  tbb::parallel_for(std::size_t{0}, closing.size(), [&](std::size_t i) {
    const Rigid3d world_from_gripper = target.world_from_target * closing[i].candidate.target_from_gripper;
    const std::array<GripperBox, 3> swept = SweptBoxes(g, closing[i].candidate.opening);
    for (const GripperBox& box : swept) {
      if ((hits[i] = scene.FirstHit(BoxPose(world_from_gripper, box), box.size)) >= 0) return;
    }
    if (PointsInside(target.seen, world_from_gripper, swept, options.contact_tolerance_m) >= options.min_seen_points) {
      hits[i] = target.body;
      return;
    }
    const Eigen::Vector3d between(g.finger_width_m, closing[i].candidate.opening, g.finger_length_m);
    hits[i] = scene.FirstHit(world_from_gripper, between, target.body);
  });
  std::vector<Evaluated> distinct;  // collision-free, best first, each kept once
  for (std::size_t i = 0; i < closing.size(); ++i) {
    const int hit = hits[i];
    if (hit >= 0) {
      ++(hit == bodies.table    ? result.blocked_by_table
         : hit == target.body   ? result.blocked_by_itself
         : hit == bodies.cloud  ? result.blocked_by_cloud
                                : result.blocked_by_objects);
      continue;
    }
    ++result.collision_free;
    const bool seen = std::any_of(distinct.begin(), distinct.end(), [&](const Evaluated& kept) {
      return SameGrasp(target, kept.candidate.target_from_gripper, closing[i].candidate.target_from_gripper);
    });
    if (!seen && distinct.size() < static_cast<std::size_t>(options.evaluated_grasps)) distinct.push_back(closing[i]);
  }

  // The object's poses the robustness draws, the same for every grasp of it.
  Rng rng(Rng::DeriveSeed(options.seed, static_cast<std::uint64_t>(target.index) + (target.kind == "primitive" ? 0 : 500)));
  std::vector<Rigid3d> target_from_drawn(static_cast<std::size_t>(options.robustness_samples));
  for (Rigid3d& delta : target_from_drawn) {
    delta = Rigid3d::FromRotationVector(rng.NormalVector3(target.sigma_rad), rng.NormalVector3(target.sigma_m));
  }
  std::vector<Grasp> grasps;
  for (const Evaluated& e : distinct) {
    const Rigid3d world_from_gripper = target.world_from_target * e.candidate.target_from_gripper;
    const std::array<GripperBox, 3> swept = SweptBoxes(g, e.candidate.opening);
    int held = 0;
    for (const Rigid3d& delta : target_from_drawn) {
      const Rigid3d world_from_drawn = target.world_from_target * delta;
      const bool touched = std::any_of(swept.begin(), swept.end(), [&](const GripperBox& box) {
        return scene.Touches(target.body, world_from_drawn, BoxPose(world_from_gripper, box), box.size);
      });
      if (touched) continue;
      if (Close(target, delta.Inverse() * e.candidate.target_from_gripper, e.candidate.opening, options)) ++held;
    }
    Grasp grasp;
    grasp.world_from_gripper = world_from_gripper;
    grasp.world_from_pre_grasp = BackAlongApproach(world_from_gripper, g.approach_distance_m);
    grasp.world_from_retreat =
        Rigid3d(world_from_gripper.rotation, world_from_gripper.translation + g.retreat_distance_m * world_up);
    grasp.opening = e.candidate.opening;
    grasp.width = e.closing.width;
    grasp.antipodality = e.closing.antipodality;
    grasp.contact = e.closing.contact;
    grasp.centre_distance_m = e.closing.centre_distance;
    grasp.quality = e.closing.quality;
    grasp.robustness = static_cast<double>(held) / static_cast<double>(target_from_drawn.size());
    if (grasp.robustness < options.min_robustness) {
      ++result.fragile;
      continue;
    }
    grasps.push_back(grasp);
  }
  std::stable_sort(grasps.begin(), grasps.end(), [](const Grasp& a, const Grasp& b) { return a.score() > b.score(); });
  if (grasps.size() > static_cast<std::size_t>(options.max_grasps)) grasps.resize(static_cast<std::size_t>(options.max_grasps));
  result.grasps = std::move(grasps);
  return result;
}

// Centre of mass of a closed mesh (signed tetrahedra); the area centroid where it encloses no volume.
Eigen::Vector3d CentreOfMass(const TriangleMesh& mesh) {
  double volume = 0, area = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero(), area_moment = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    moment += v * (a + b + c) / 4.0;
    const double s = 0.5 * (b - a).cross(c - a).norm();
    area += s;
    area_moment += s * (a + b + c) / 3.0;
  }
  if (std::abs(volume) > 1e-9) return moment / volume;
  return area > 0 ? Eigen::Vector3d(area_moment / area) : Eigen::Vector3d::Zero();
}

double RadiusAbout(const TriangleMesh& mesh, const Eigen::Vector3d& centre) {
  double radius = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) radius = std::max(radius, (v.cast<double>() - centre).norm());
  return radius;
}

// The bare surface (no materials or textures) for ray casting.
std::unique_ptr<RenderScene> SurfaceOf(const TriangleMesh& mesh) {
  TriangleMesh bare;
  bare.vertices = mesh.vertices;
  bare.triangles = mesh.triangles;
  auto scene = std::make_unique<RenderScene>();
  scene->AddMesh(std::move(bare), RenderLabels{});
  scene->Commit();
  return scene;
}

std::vector<Eigen::Quaterniond> PrimitiveSymmetries(const Primitive& shape) {
  std::vector<Eigen::Quaterniond> rotations;
  if (shape.type == Primitive::Type::kCuboid) {
    rotations.push_back(Eigen::Quaterniond::Identity());
    for (int axis = 0; axis < 3; ++axis) {
      rotations.emplace_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::Unit(axis)));
    }
    return rotations;
  }
  constexpr int kSteps = 36;
  for (const Eigen::Quaterniond& flip :
       {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))}) {
    for (int k = 0; k < kSteps; ++k) {
      rotations.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(2 * M_PI * k / kSteps, Eigen::Vector3d::UnitZ())) * flip);
    }
  }
  return rotations;
}

// The unexplained points beyond `halo` of the table plane and of every object's solid (a known
// object's cuboid): the obstacles. Those in a primitive's halo (where it is the nearest solid)
// join its seen surface, `seen` per primitive.
std::vector<Eigen::Vector3d> Obstacles(const SceneModel& model, const std::vector<ObjectModel>& models,
                                       const std::vector<Eigen::Vector3d>& unexplained, double halo,
                                       std::vector<std::vector<Eigen::Vector3d>>* seen) {
  std::vector<std::optional<Primitive>> solids;
  for (const ScenePrimitive& p : model.primitives) solids.push_back(p.shape);
  for (const std::optional<Primitive>& cuboid : KnownObjectCuboids(model, models)) solids.push_back(cuboid);
  constexpr int kSurface = -2, kObstacle = -1;  // in the table's halo or a known object's; neither
  std::vector<int> owner(unexplained.size(), kObstacle);
  tbb::parallel_for(std::size_t{0}, unexplained.size(), [&](std::size_t i) {
    const Eigen::Vector3d& p = unexplained[i];
    if (model.table_plane && model.table_plane->head<3>().dot(p) + (*model.table_plane)[3] < halo) {
      owner[i] = kSurface;
      return;
    }
    double nearest = halo;
    for (std::size_t k = 0; k < solids.size(); ++k) {
      if (!solids[k]) continue;
      const double distance = solids[k]->SignedDistance(p);
      if (distance >= nearest) continue;
      nearest = distance;
      owner[i] = k < model.primitives.size() ? static_cast<int>(k) : kSurface;
    }
  });
  seen->assign(model.primitives.size(), {});
  std::vector<Eigen::Vector3d> obstacles;
  for (std::size_t i = 0; i < unexplained.size(); ++i) {
    if (owner[i] == kObstacle) obstacles.push_back(unexplained[i]);
    if (owner[i] >= 0) (*seen)[static_cast<std::size_t>(owner[i])].push_back(unexplained[i]);
  }
  return obstacles;
}

}  // namespace

GraspCloud GraspCloudOf(const PointCloud& cloud, const CloudLabels& labels) {
  THROW_CHECK(labels.label.size() == cloud.size() && labels.index.size() == cloud.size());
  GraspCloud out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    if (labels.label[i] == PointLabel::kNone) out.unexplained.push_back(p);
    if (labels.label[i] != PointLabel::kPrimitive) continue;
    const std::size_t index = static_cast<std::size_t>(labels.index[i]);
    if (out.on_primitives.size() <= index) out.on_primitives.resize(index + 1);
    out.on_primitives[index].push_back(p);
  }
  return out;
}

GraspPlan PlanGrasps(const SceneModel& model, const std::vector<ObjectModel>& models, const GraspCloud& cloud,
                     const Eigen::Vector3d& world_up, const GraspOptions& options) {
  THROW_CHECK_OPTIONS(options);
  Timer timer;
  GraspPlan plan;
  plan.gripper = options.gripper;
  plan.world_up = world_up.normalized();
  CollisionScene scene;
  SceneBodies bodies;
  if (model.table_plane) bodies.table = scene.AddHalfspaceBelow(*model.table_plane);
  std::vector<Target> targets;
  std::vector<std::vector<Candidate>> candidates;
  const double deg = M_PI / 180.0;
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    const Primitive& shape = model.primitives[i].shape;
    Target target;
    target.name = PrimitiveName(i);
    target.kind = "primitive";
    target.index = static_cast<int>(i);
    target.world_from_target = shape.world_from_shape;
    TriangleMesh surface = shape.ToMesh();
    surface.Transform(shape.world_from_shape.Inverse());
    target.radius = RadiusAbout(surface, Eigen::Vector3d::Zero());
    target.surface = SurfaceOf(surface);
    target.body = scene.AddPrimitive(shape);
    target.symmetries = PrimitiveSymmetries(shape);
    target.sigma_m = options.primitive_sigma_m;
    target.sigma_rad = options.primitive_sigma_deg * deg;
    candidates.push_back(shape.type == Primitive::Type::kCuboid
                             ? CuboidCandidates(shape.size, options)
                             : CylinderCandidates(shape.radius(), shape.height(),
                                                  shape.world_from_shape.rotation.inverse() * plan.world_up, options));
    targets.push_back(std::move(target));
  }
  const std::vector<std::string> names = ObjectInstanceNames(model);
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const SceneObject& object = model.objects[i];
    const ObjectModel* known = FindObjectModel(models, object.name);
    if (known == nullptr || known->mesh.triangles.empty()) continue;
    Target target;
    target.name = names[i];
    target.kind = "known_object";
    target.index = static_cast<int>(i);
    target.world_from_target = object.world_from_object;
    target.centre_of_mass = CentreOfMass(known->mesh);
    target.radius = RadiusAbout(known->mesh, target.centre_of_mass);
    target.surface = SurfaceOf(known->mesh);
    target.body = scene.AddMesh(known->mesh, object.world_from_object);
    target.symmetries = known->SymmetryRotations(36);
    target.sigma_m = options.object_sigma_m;
    target.sigma_rad = options.object_sigma_deg * deg;
    candidates.push_back(MeshCandidates(target, known->mesh, object.world_from_object.rotation.inverse() * plan.world_up, options));
    targets.push_back(std::move(target));
  }
  std::vector<std::vector<Eigen::Vector3d>> seen;  // per primitive
  bodies.cloud = scene.AddOccupiedCells(Obstacles(model, models, cloud.unexplained, options.halo_m, &seen),
                                        options.occupancy_resolution_m, options.min_cell_points);
  for (Target& target : targets) {
    if (target.kind != "primitive") continue;
    const std::size_t index = static_cast<std::size_t>(target.index);
    target.seen = std::move(seen[index]);
    if (index < cloud.on_primitives.size()) {
      target.seen.insert(target.seen.end(), cloud.on_primitives[index].begin(), cloud.on_primitives[index].end());
    }
  }
  plan.objects.resize(targets.size());
  tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t t) {
    plan.objects[t] = GraspTarget(targets[t], std::move(candidates[t]), scene, bodies, model.table_plane, plan.world_up, options);
  });
  plan.seconds = timer.ElapsedSeconds();
  return plan;
}

}  // namespace mvf
