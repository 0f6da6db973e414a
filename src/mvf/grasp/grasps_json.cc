#include "mvf/grasp/grasps_json.h"

#include "mvf/io/atomic_file.h"
#include "mvf/io/json_fields.h"

namespace mvf {
namespace {

nlohmann::json GraspToJson(const Grasp& grasp) {
  return {{"world_from_gripper", RigidToJson(grasp.world_from_gripper)},
          {"world_from_pre_grasp", RigidToJson(grasp.world_from_pre_grasp)},
          {"world_from_retreat", RigidToJson(grasp.world_from_retreat)},
          {"opening", grasp.opening},
          {"width", grasp.width},
          {"antipodality", grasp.antipodality},
          {"contact", grasp.contact},
          {"centre_distance_m", grasp.centre_distance_m},
          {"quality", grasp.quality},
          {"robustness", grasp.robustness},
          {"score", grasp.score()}};
}

nlohmann::json PoseMessage(const Rigid3d& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  return {{"position", {{"x", pose.translation.x()}, {"y", pose.translation.y()}, {"z", pose.translation.z()}}},
          {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

nlohmann::json Vector3Message(const Eigen::Vector3d& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }

nlohmann::json Posture(double gap) {
  return {{"joint_names", {"finger_joint"}}, {"points", {{{"positions", {0.5 * gap}}, {"time_from_start", {{"sec", 0}, {"nanosec", 0}}}}}}};
}

}  // namespace

nlohmann::json GraspPlanToJson(const GraspPlan& plan) {
  nlohmann::json objects = nlohmann::json::array();
  for (const ObjectGrasps& object : plan.objects) {
    nlohmann::json grasps = nlohmann::json::array();
    for (const Grasp& grasp : object.grasps) grasps.push_back(GraspToJson(grasp));
    objects.push_back({{"object", object.object},
                       {"kind", object.kind},
                       {"index", object.index},
                       {"candidates", object.candidates},
                       {"closing", object.closing},
                       {"collision_free", object.collision_free},
                       {"blocked_by", {{"table", object.blocked_by_table},
                                       {"itself", object.blocked_by_itself},
                                       {"objects", object.blocked_by_objects},
                                       {"cloud", object.blocked_by_cloud}}},
                       {"fragile", object.fragile},
                       {"grasps", std::move(grasps)}});
  }
  return {{"format", kGraspsFormat},
          {"gripper", plan.gripper},
          {"world_up", Vector3ToJson(plan.world_up)},
          {"seconds", plan.seconds},
          {"objects", std::move(objects)}};
}

void WriteGraspPlan(const GraspPlan& plan, const std::filesystem::path& path) {
  WriteJsonAtomically(path, GraspPlanToJson(plan));
}

GraspPlan ReadGraspPlan(const std::filesystem::path& path) {
  const nlohmann::json root = ReadJsonFile(path);
  const JsonFields fields(path);
  const std::string format = fields.String(fields.Member(root, "", "format"), "format");
  if (format != kGraspsFormat) fields.Fail("format", "expected \"" + std::string(kGraspsFormat) + "\", got \"" + format + "\"");
  GraspPlan plan;
  try {
    plan.gripper = fields.Member(root, "", "gripper").get<GripperOptions>();
  } catch (const std::exception& error) {
    fields.Fail("gripper", error.what());
  }
  plan.world_up = fields.Vector3(fields.Member(root, "", "world_up"), "world_up");
  plan.seconds = fields.Number(fields.Member(root, "", "seconds"), "seconds");
  const nlohmann::json& objects = fields.Array(fields.Member(root, "", "objects"), "objects");
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const std::string at = Field("objects", i);
    ObjectGrasps object;
    object.object = fields.String(fields.Member(objects[i], at, "object"), Field(at, "object"));
    object.kind = fields.String(fields.Member(objects[i], at, "kind"), Field(at, "kind"));
    if (object.kind != "primitive" && object.kind != "known_object") {
      fields.Fail(Field(at, "kind"), "expected \"primitive\" or \"known_object\", got \"" + object.kind + "\"");
    }
    object.index = fields.Integer(fields.Member(objects[i], at, "index"), Field(at, "index"));
    object.candidates = fields.Integer(fields.Member(objects[i], at, "candidates"), Field(at, "candidates"));
    object.closing = fields.Integer(fields.Member(objects[i], at, "closing"), Field(at, "closing"));
    object.collision_free = fields.Integer(fields.Member(objects[i], at, "collision_free"), Field(at, "collision_free"));
    const std::string blocked_at = Field(at, "blocked_by");
    const nlohmann::json& blocked = fields.Member(objects[i], at, "blocked_by");
    const auto count = [&](const char* key) { return fields.Integer(fields.Member(blocked, blocked_at, key), Field(blocked_at, key)); };
    object.blocked_by_table = count("table");
    object.blocked_by_itself = count("itself");
    object.blocked_by_objects = count("objects");
    object.blocked_by_cloud = count("cloud");
    object.fragile = fields.Integer(fields.Member(objects[i], at, "fragile"), Field(at, "fragile"));
    const nlohmann::json& grasps = fields.Array(fields.Member(objects[i], at, "grasps"), Field(at, "grasps"));
    for (std::size_t k = 0; k < grasps.size(); ++k) {
      const std::string g = Field(Field(at, "grasps"), k);
      const auto number = [&](const char* key) { return fields.Number(fields.Member(grasps[k], g, key), Field(g, key)); };
      const auto rigid = [&](const char* key) { return fields.Rigid(fields.Member(grasps[k], g, key), Field(g, key)); };
      Grasp grasp;
      grasp.world_from_gripper = rigid("world_from_gripper");
      grasp.world_from_pre_grasp = rigid("world_from_pre_grasp");
      grasp.world_from_retreat = rigid("world_from_retreat");
      grasp.opening = number("opening");
      grasp.width = number("width");
      grasp.antipodality = number("antipodality");
      grasp.contact = number("contact");
      grasp.centre_distance_m = number("centre_distance_m");
      grasp.quality = number("quality");
      grasp.robustness = number("robustness");
      object.grasps.push_back(grasp);
    }
    plan.objects.push_back(std::move(object));
  }
  return plan;
}

void WriteMoveItGrasps(const GraspPlan& plan, const std::filesystem::path& path) {
  nlohmann::json grasps = nlohmann::json::array();
  for (const ObjectGrasps& object : plan.objects) {
    if (object.grasps.empty()) continue;
    const Grasp& best = object.grasps.front();
    const double distance = plan.gripper.approach_distance_m;
    grasps.push_back(
        {{"id", object.object + "_grasp_0"},
         {"pre_grasp_posture", Posture(best.opening)},
         {"grasp_posture", Posture(best.width)},
         {"grasp_pose", {{"header", {{"frame_id", "world"}}}, {"pose", PoseMessage(best.world_from_gripper)}}},
         {"grasp_quality", best.score()},
         {"pre_grasp_approach",
          {{"direction", {{"header", {{"frame_id", "gripper"}}}, {"vector", Vector3Message(Eigen::Vector3d::UnitZ())}}},
           {"desired_distance", distance},
           {"min_distance", 0.5 * distance}}},
         {"post_grasp_retreat",
          {{"direction", {{"header", {{"frame_id", "world"}}}, {"vector", Vector3Message(plan.world_up)}}},
           {"desired_distance", plan.gripper.retreat_distance_m},
           {"min_distance", 0.5 * plan.gripper.retreat_distance_m}}},
         {"max_contact_force", 0.0},
         {"allowed_touch_objects", {object.object}}});
  }
  WriteJsonAtomically(path, grasps);
}

}  // namespace mvf
