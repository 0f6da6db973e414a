// OUT/grasps.json (the grasp plan: per object, its ranked grasps) and OUT/moveit_grasps.json (the
// top grasp of each object shaped as moveit_msgs/Grasp). docs/formats.md describes both.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "mvf/grasp/grasp_planner.h"

namespace mvf {

inline constexpr char kGraspsFormat[] = "mvfusion.grasps/1";

nlohmann::json GraspPlanToJson(const GraspPlan& plan);
// Written atomically.
void WriteGraspPlan(const GraspPlan& plan, const std::filesystem::path& path);
// Throws std::runtime_error naming the file, the field and the problem.
GraspPlan ReadGraspPlan(const std::filesystem::path& path);

// One moveit_msgs/Grasp per object with a grasp (its best), as JSON with the message's field
// names: grasp_pose (frame "world"), pre_grasp_approach along the gripper's z (frame "gripper"),
// post_grasp_retreat along the world's up, pre_grasp_posture and grasp_posture as the gap of each
// finger from the centre (joint "finger_joint": half the opening, half the width), grasp_quality
// (quality times robustness) and allowed_touch_objects (the object). Written atomically.
void WriteMoveItGrasps(const GraspPlan& plan, const std::filesystem::path& path);

}  // namespace mvf
