// A parallel-jaw gripper as the grasp planner (grasp_planner.h), its collision checks and the
// simulator (grasp_simulation.h) see it: two finger boxes and a palm box.
//
// The gripper frame is MoveIt's grasp frame as the Franka Hand's TCP defines it: its origin (the
// tool centre point) halfway between the two finger pads, at the middle of their length; z the
// approach direction (from the palm out along the fingers); y the closing axis (the fingers move
// along -y and +y towards the origin); x = y cross z. A grasp's `world_from_gripper` puts this
// frame in the world.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"

namespace mvf {

struct GripperOptions {
  double max_opening_m = 0.08;        // widest gap between the finger pads, (0, 0.5]
  double finger_length_m = 0.045;     // along z, the pads' length, (0, 0.3]
  double finger_width_m = 0.02;       // along x, (0, 0.1]
  double finger_thickness_m = 0.012;  // along y, (0, 0.05]
  // The palm (the hand's body): a box behind the fingers along -z, centred on the z axis.
  double palm_size_x_m = 0.06;   // (0, 0.5]
  double palm_size_y_m = 0.205;  // (0, 0.5], at least the open fingers' span
  double palm_size_z_m = 0.065;  // (0, 0.5]
  // The pre-grasp pose lies this far back along -z; the approach from it to the grasp is checked.
  double approach_distance_m = 0.1;  // [0.01, 0.5]
  double retreat_distance_m = 0.1;   // the lift after closing, along the world's up, [0, 0.5]
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(GripperOptions);

// Grippers whose dimensions the CLI's `--gripper` sets (approximate outer dimensions from the
// vendors' data sheets: Franka Hand 0-80 mm, Robotiq 2F-85 0-85 mm).
enum class GripperPreset { kFrankaHand, kRobotiq2F85 };
MVF_DEFINE_ENUM_NAMES(GripperPreset, {GripperPreset::kFrankaHand, "franka_hand"}, {GripperPreset::kRobotiq2F85, "robotiq_2f85"});
GripperOptions MakeGripper(GripperPreset preset);

// An oriented box in the gripper frame.
struct GripperBox {
  Eigen::Vector3d centre;
  Eigen::Vector3d size;
};
// The left finger (+y), the right finger (-y) and the palm with the pads `opening` metres apart.
std::array<GripperBox, 3> GripperBoxes(const GripperOptions& gripper, double opening);

// The gripper's pose `distance` metres back along its approach axis (-z).
Rigid3d BackAlongApproach(const Rigid3d& world_from_gripper, double distance);

}  // namespace mvf
