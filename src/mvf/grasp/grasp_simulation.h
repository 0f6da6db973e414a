// A grasp tried in a physics simulator (MuJoCo's C API; docs/references.md), as grasp planners are
// benchmarked (ACRONYM closes the gripper on the object in simulation and checks that it stays in
// the hand): the scene's bodies with mass and friction resting on the table, a free-floating
// gripper of gripper.h's geometry held by a weld to a driven (mocap) body, taken to the pre-grasp
// pose, along the approach to the grasp, closed with a force limit, lifted and held. For
// benchmarks and tests: the pipeline never simulates.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/mesh.h"
#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/grasp/grasp_planner.h"
#include "mvf/grasp/gripper.h"
#include "mvf/util/options.h"

namespace mvf {

struct GraspSimulationOptions {
  double timestep_s = 0.0005;    // (0, 0.01]; 1 ms went unstable squeezing objects in touching clutter
  double density_kg_m3 = 400;    // of every object (packaged groceries), (0, 20000]
  double friction = 0.8;         // sliding friction of every contact, (0, 2]
  double grip_force_n = 70;      // each finger's force limit (the Franka Hand's continuous force), (0, 500]
  double approach_s = 0.5;       // from the pre-grasp pose to the grasp, (0, 10]
  double close_s = 0.6;          // (0, 10]
  double lift_m = 0.1;           // along the world's up, (0, 1]
  double lift_s = 1.0;           // (0, 10]
  double hold_s = 2.0;           // [0, 10]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(GraspSimulationOptions);

// A body of the simulated scene: a solid, or a mesh whose convex hull collides (MuJoCo's mesh
// collisions are convex).
struct SimulatedBody {
  std::optional<Primitive> solid;  // world frame
  TriangleMesh mesh;               // object frame, where `solid` is empty
  Rigid3d world_from_mesh;
};

struct SimulatedScene {
  Eigen::Vector4d table = Eigen::Vector4d(0, 0, 1, 0);  // (n, d), n.x + d = 0, n up; gravity along -n
  Eigen::Vector3d table_centre = Eigen::Vector3d::Zero();  // a point of the plane under the objects
  std::vector<SimulatedBody> bodies;
};

enum class GraspOutcome {
  kHeld,       // lifted and still between the fingers after the hold
  kCollision,  // the gripper touched something before it closed
  kDropped,    // closed, but the object was not lifted or slipped out
};
MVF_DEFINE_ENUM_NAMES(GraspOutcome, {GraspOutcome::kHeld, "held"}, {GraspOutcome::kCollision, "collision"},
                      {GraspOutcome::kDropped, "dropped"});

// Tries `grasp` on body `target` of `scene`. Throws std::runtime_error when MuJoCo cannot build
// the model (its message).
GraspOutcome SimulateGrasp(const SimulatedScene& scene, int target, const Grasp& grasp, const GripperOptions& gripper,
                           const GraspSimulationOptions& options = {});

}  // namespace mvf
