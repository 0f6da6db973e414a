#include "mvf/grasp/gripper.h"

#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(GripperOptions, max_opening_m, finger_length_m, finger_width_m, finger_thickness_m,
                        palm_size_x_m, palm_size_y_m, palm_size_z_m, approach_distance_m, retreat_distance_m)

bool GripperOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("max_opening_m", max_opening_m, 0.0, 0.5)
      .InOpenClosed("finger_length_m", finger_length_m, 0.0, 0.3)
      .InOpenClosed("finger_width_m", finger_width_m, 0.0, 0.1)
      .InOpenClosed("finger_thickness_m", finger_thickness_m, 0.0, 0.05)
      .InOpenClosed("palm_size_x_m", palm_size_x_m, 0.0, 0.5)
      .InOpenClosed("palm_size_y_m", palm_size_y_m, 0.0, 0.5)
      .That(palm_size_y_m >= max_opening_m + 2 * finger_thickness_m, "palm_size_y_m", palm_size_y_m,
            "must be at least the open fingers' span, max_opening_m + 2 finger_thickness_m")
      .InOpenClosed("palm_size_z_m", palm_size_z_m, 0.0, 0.5)
      .InRange("approach_distance_m", approach_distance_m, 0.01, 0.5)
      .InRange("retreat_distance_m", retreat_distance_m, 0.0, 0.5);
}

GripperOptions MakeGripper(GripperPreset preset) {
  GripperOptions gripper;  // the Franka Hand's
  if (preset == GripperPreset::kRobotiq2F85) {
    gripper.max_opening_m = 0.085;
    gripper.finger_length_m = 0.038;
    gripper.finger_width_m = 0.022;
    gripper.finger_thickness_m = 0.01;
    gripper.palm_size_x_m = 0.075;
    gripper.palm_size_y_m = 0.15;
    gripper.palm_size_z_m = 0.11;
  }
  return gripper;
}

std::array<GripperBox, 3> GripperBoxes(const GripperOptions& gripper, double opening) {
  const Eigen::Vector3d finger(gripper.finger_width_m, gripper.finger_thickness_m, gripper.finger_length_m);
  const double offset = 0.5 * (opening + gripper.finger_thickness_m);
  return {GripperBox{Eigen::Vector3d(0, offset, 0), finger}, GripperBox{Eigen::Vector3d(0, -offset, 0), finger},
          GripperBox{Eigen::Vector3d(0, 0, -0.5 * (gripper.finger_length_m + gripper.palm_size_z_m)),
                     Eigen::Vector3d(gripper.palm_size_x_m, gripper.palm_size_y_m, gripper.palm_size_z_m)}};
}

Rigid3d BackAlongApproach(const Rigid3d& world_from_gripper, double distance) {
  return Rigid3d(world_from_gripper.rotation,
                 world_from_gripper.translation - distance * (world_from_gripper.rotation * Eigen::Vector3d::UnitZ()));
}

}  // namespace mvf
