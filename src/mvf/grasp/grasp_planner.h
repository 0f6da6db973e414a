// Parallel-jaw grasps for every object of the integrated scene (Level 2's solids and Level 3's
// known objects), collision-free against the whole scene.
//
//  1. Candidates in each object's own frame: a cuboid across each pair of parallel faces
//     narrower than the opening, from each of the four sides around that pair, at up to three
//     depths and five offsets along the face; a cylinder around its axis (side grasps at up to five heights),
//     across its diameter from either end and across its height where it is short enough; a
//     known object's mesh from antipodal point pairs (two surface points whose normals lie within
//     the friction cone of the line joining them, as Dex-Net and GPD sample; docs/references.md),
//     approached from directions around that line.
//  2. The closing: rays from a grid on each finger pad along the closing axis find where each
//     finger stops; a candidate whose fingers do not both meet the object within the friction cone
//     is dropped. Its quality is the product of the antipodality (the contact normals against the
//     cone), the share of the pads in contact and how near the closing line passes to the centre
//     of mass.
//  3. Collisions (collision_scene.h, FCL): the open fingers and the palm swept along the approach
//     from the pre-grasp pose to the grasp, against the table's half-space, every other solid and
//     known object, the dense cloud's points that no object explains (integration/cloud_labels.h)
//     and the object itself; and the space between the fingers, which they close through, against
//     everything but the object (a neighbour there would be squeezed with it); and, for a Level 2
//     solid, its object's seen surface in the cloud against the sweep (a fit that misses part of
//     the object). No approach from under the table (the approach axis may rise only a
//     little above the horizontal); the fingertips stay clear of the table. Of the collision-free
//     candidates, equivalent ones (within 5 mm and 10 deg, up to the object's symmetries and the
//     gripper's own half turn about its approach axis) are kept once, the best.
//  4. Robustness: the share of poses of the object, drawn about its estimate with the level's
//     accuracy, at which the grasp still closes on it within the cone and its approach does not
//     hit it; grasps below `min_robustness` are not written. Grasps are ranked by quality times
//     robustness.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/grasp/gripper.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/scene_model.h"
#include "mvf/objects/object_model.h"
#include "mvf/util/options.h"

namespace mvf {

struct GraspOptions {
  GripperOptions gripper;
  double friction_coefficient = 0.5;  // of the contacts: the cone's half angle is atan(mu), (0, 2]
  // The fingers open this much wider than the object on each side while approaching (up to the
  // gripper's maximum opening); an object needs at least `min_clearance_m` on each side. Metres.
  double clearance_m = 0.01;      // (0, 0.05]
  double min_clearance_m = 0.002;  // (0, clearance_m]
  // No approach from under the table: it may rise at most this far above the horizontal (the table
  // plane's or the estimated cloud's tilt under a side approach), degrees, [0, 60].
  double max_approach_elevation_deg = 15;
  // The fingertips stop this far above the table: a grasp that would take them lower moves back
  // along its approach (by at most half the pads' length). Metres, [0, 0.05].
  double table_clearance_m = 0.005;
  int pad_samples = 5;  // rays per finger pad along its length and its width (pad_samples^2), [2, 16]
  // A pad point touches when it is within this of the finger's first contact, metres, (0, 0.01].
  double contact_tolerance_m = 0.002;
  int mesh_samples = 400;        // surface points tried as antipodal contacts of a known object, [10, 10000]
  int approach_directions = 8;   // around a mesh grasp's closing line, and a cylinder's side grasps: 12 (1.5x), [2, 64]
  // What the robustness draws: the pose error of a Level 2 solid and of a Level 3 object, one sigma
  // per axis (the benchmarks' ADD-S AUC near 0.97 over 0-10 cm: about 3 mm; a solid's position
  // has longer tails, 8 and 34 mm off where the grasp benchmark's top-1 grasps failed at 3 mm:
  // docs/decisions/2026-12-24-grasp-robustness.md).
  double primitive_sigma_m = 0.005;    // [0, 0.05]
  double primitive_sigma_deg = 2.0;    // [0, 20]
  double object_sigma_m = 0.003;       // [0, 0.05]
  double object_sigma_deg = 2.0;       // [0, 20]
  int robustness_samples = 16;   // [1, 256]
  // A grasp that holds at fewer of the drawn poses is not written: at the level's pose error it
  // would fail too often (the grasp benchmark's top-1 failures in the simulator had 0.25-0.75;
  // docs/decisions/2026-12-24-grasp-robustness.md). [0, 1]
  double min_robustness = 0.8;
  // A grasp of lower quality does not count as closing: its pads barely touch, or its closing line
  // passes at the object's edge (the grasp benchmark's two top-1 grasps under 0.01 both dropped
  // their can, every one from 0.08 on held; docs/benchmarks.md). [0, 1]
  double min_quality = 0.05;
  // Collision-free candidates, best quality first, whose robustness is evaluated; the best
  // `max_grasps` of them by quality times robustness are kept. Per object.
  int evaluated_grasps = 32;  // [1, 1000]
  int max_grasps = 10;        // [1, evaluated_grasps]
  // The cloud's unexplained points occupy cells of this edge where at least `min_cell_points` fall
  // (fewer are stereo noise).
  double occupancy_resolution_m = 0.01;  // (0.002, 0.1]
  // (stereo noise is sparse: a surface of the benchmarks' clouds puts 20-40 points in a 1 cm cell)
  int min_cell_points = 8;               // [1, 1000]
  // An unexplained point this close to the table plane or to an object's solid (a known object's
  // cuboid) is taken for that surface's halo in the stereo cloud, not for an obstacle. Metres,
  // [0, 0.05].
  double halo_m = 0.015;
  // A finger's or the palm's sweep that holds at least this many points of its primitive's seen
  // surface (GraspCloud; counted deeper than contact_tolerance_m inside the box) is blocked by the
  // object itself, whatever its solid says: where a fit misses part of the object, the cloud still
  // shows it. [1, 1000]
  int min_seen_points = 8;
  // A primitive's grasp closes on surface the cameras saw: each finger's contact (the mean of its
  // touching pad points) has at least min_seen_points of its object's seen surface within this
  // distance. A solid fitted to part of an object has faces no camera saw (a lying cylinder fitted
  // at half its length: grasped end to end, one finger lands on the rest of it). Metres, [0, 0.05];
  // 0: no test. Known objects are not tested (their meshes are whole).
  double seen_contact_radius_m = 0.01;
  std::uint64_t seed = 1;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(GraspOptions);

struct Grasp {
  Rigid3d world_from_gripper;  // gripper.h's frame at the grasp
  Rigid3d world_from_pre_grasp;  // approach_distance back along the approach axis
  Rigid3d world_from_retreat;    // retreat_distance up from the grasp
  double opening = 0;   // the fingers' gap while approaching, metres
  double width = 0;     // the gap when both fingers touch: the object's width between them
  double antipodality = 0;  // 1: both contact normals along the closing axis; 0: on the friction cone
  double contact = 0;       // share of the pads in contact (the smaller finger's)
  double centre_distance_m = 0;  // of the closing line from the object's centre of mass
  double quality = 0;     // antipodality * contact * (1 - centre_distance / object radius), [0, 1]
  double robustness = 0;  // share of the drawn object poses at which it still holds, [0, 1]
  double score() const { return quality * robustness; }
};

struct ObjectGrasps {
  std::string object;  // primitive_NNN, or the known object's name (NAME_2, ... for further instances)
  std::string kind;    // "primitive" or "known_object"
  int index = 0;       // into the scene model's primitives or objects
  int candidates = 0;      // synthesised
  int closing = 0;         // that close on the object within the friction cone (a primitive: on its seen surface)
  int collision_free = 0;  // of those: free along the approach and at the grasp
  // Of those closing, the ones whose approach hits something, by what the first box it hits
  // meets first: the table, the object itself, another object, the cloud's unexplained points.
  int blocked_by_table = 0, blocked_by_itself = 0, blocked_by_objects = 0, blocked_by_cloud = 0;
  // Distinct collision-free grasps left out for a robustness under `min_robustness`.
  int fragile = 0;
  std::vector<Grasp> grasps;  // ranked, best first
};

struct GraspPlan {
  GripperOptions gripper;
  Eigen::Vector3d world_up = Eigen::Vector3d::UnitZ();  // what the retreat lifts along
  std::vector<ObjectGrasps> objects;  // primitives, then known objects, in the model's order
  double seconds = 0;
  std::size_t NumGrasps() const;
  // "42 grasps for 5 of 6 objects (none for primitive_003)".
  std::string BriefReport() const;
};

// What the dense cloud shows the grasps (world frame; either part may be empty). `unexplained`:
// the points no object explains, obstacles where they are beyond every surface's halo.
// `on_primitives[i]`: the points labelled with the model's primitive i; with the unexplained points
// in its halo they are where its object's surface was seen, which a finger must not sweep through
// even where the solid (a fit, which may miss part of the object) says it is free. (A known
// object's mesh at its fused pose is exact where its labels, by its cuboid, are not: its points
// are not used so.)
struct GraspCloud {
  std::vector<Eigen::Vector3d> unexplained;
  std::vector<std::vector<Eigen::Vector3d>> on_primitives;
};

// `cloud` under `labels` (LabelCloud of the model the grasps are planned in).
GraspCloud GraspCloudOf(const PointCloud& cloud, const CloudLabels& labels);

// The scene's up: the table plane's normal, else against the capture's gravity, else world z.
Eigen::Vector3d SceneUp(const SceneModel& model, const std::optional<Eigen::Vector3d>& gravity);

// Grasps of every primitive and known object of `model` (integrated: IntegrateLevels), against
// the table plane, every other object, the cloud's unexplained points beyond the surfaces' halo and
// each primitive's seen surface (`cloud`). `models` holds the known objects' meshes by name (an
// object without one gets no grasps).
GraspPlan PlanGrasps(const SceneModel& model, const std::vector<ObjectModel>& models,
                     const GraspCloud& cloud, const Eigen::Vector3d& world_up,
                     const GraspOptions& options);

}  // namespace mvf
