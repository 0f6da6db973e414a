#include "mvf/grasp/grasp_simulation.h"

#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(GraspSimulationOptions, timestep_s, density_kg_m3, friction, grip_force_n, approach_s, close_s,
                        lift_m, lift_s, hold_s)

bool GraspSimulationOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InOpenClosed("timestep_s", timestep_s, 0.0, 0.01)
      .InOpenClosed("density_kg_m3", density_kg_m3, 0.0, 20000.0)
      .InOpenClosed("friction", friction, 0.0, 2.0)
      .InOpenClosed("grip_force_n", grip_force_n, 0.0, 500.0)
      .InOpenClosed("approach_s", approach_s, 0.0, 10.0)
      .InOpenClosed("close_s", close_s, 0.0, 10.0)
      .InOpenClosed("lift_m", lift_m, 0.0, 1.0)
      .InOpenClosed("lift_s", lift_s, 0.0, 10.0)
      .InRange("hold_s", hold_s, 0.0, 10.0);
}

namespace {

// MuJoCo's pos and quat (w x y z) attributes of a pose.
std::string PoseAttributes(const Rigid3d& pose) {
  std::ostringstream out;
  out.precision(12);
  const Eigen::Quaterniond& q = pose.rotation;
  out << "pos=\"" << pose.translation.x() << ' ' << pose.translation.y() << ' ' << pose.translation.z() << "\" quat=\""
      << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << '"';
  return out.str();
}

std::string Vector(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(12);
  out << v.x() << ' ' << v.y() << ' ' << v.z();
  return out.str();
}

// The MJCF model: the table, the bodies (free), the gripper (free, welded to the mocap body
// "driver") with its two fingers on slide joints and position actuators with a force limit.
std::string SceneXml(const SimulatedScene& scene, const Grasp& grasp, const GripperOptions& gripper,
                     const GraspSimulationOptions& options) {
  const Eigen::Vector3d up = scene.table.head<3>().normalized();
  std::ostringstream xml;
  xml.precision(12);
  xml << "<mujoco model=\"grasp\">\n"
      << "<option timestep=\"" << options.timestep_s << "\" gravity=\"" << Vector(-9.81 * up)
      << "\" cone=\"elliptic\" impratio=\"10\"/>\n"
      << "<default><geom friction=\"" << options.friction << " 0.02 0.002\" condim=\"4\" solref=\"0.004 1\"/></default>\n"
      << "<asset>\n";
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const SimulatedBody& body = scene.bodies[i];
    if (body.solid) continue;
    xml << "<mesh name=\"mesh" << i << "\" vertex=\"";
    for (const Eigen::Vector3f& v : body.mesh.vertices) xml << v.x() << ' ' << v.y() << ' ' << v.z() << ' ';
    xml << "\"/>\n";
  }
  xml << "</asset>\n<worldbody>\n";
  // The table: a plane geom (a half-space for contacts) through the objects' table plane. Not a
  // box slab: MuJoCo's box-box collider can report a contact as deep as the slab is wide for a box
  // resting flat on it (docs/references.md, Grasps), which threw a lying box of the touching
  // scenes 1.7 m before the gripper came near.
  const Eigen::Vector3d on_plane = scene.table_centre - (up.dot(scene.table_centre) + scene.table[3]) * up;
  const Rigid3d world_from_table(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up), on_plane);
  xml << "<geom name=\"table\" type=\"plane\" size=\"1.5 1.5 0.05\" " << PoseAttributes(world_from_table) << "/>\n";
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const SimulatedBody& body = scene.bodies[i];
    xml << "<body name=\"body" << i << "\" "
        << PoseAttributes(body.solid ? body.solid->world_from_shape : body.world_from_mesh) << "><freejoint/>";
    xml << "<geom name=\"geom" << i << "\" density=\"" << options.density_kg_m3 << "\" ";
    if (!body.solid) {
      xml << "type=\"mesh\" mesh=\"mesh" << i << "\"";
    } else if (body.solid->type == Primitive::Type::kCuboid) {
      xml << "type=\"box\" size=\"" << Vector(0.5 * body.solid->size) << "\"";
    } else {
      xml << "type=\"cylinder\" size=\"" << body.solid->radius() << ' ' << 0.5 * body.solid->height() << "\"";
    }
    xml << "/></body>\n";
  }
  const std::array<GripperBox, 3> boxes = GripperBoxes(gripper, 0.0);
  const double half_travel = 0.5 * gripper.max_opening_m;
  xml << "<body name=\"driver\" mocap=\"true\" " << PoseAttributes(grasp.world_from_pre_grasp) << "/>\n"
      << "<body name=\"gripper\" " << PoseAttributes(grasp.world_from_pre_grasp) << "><freejoint/>\n"
      << "<geom name=\"palm\" type=\"box\" density=\"300\" size=\"" << Vector(0.5 * boxes[2].size) << "\" pos=\""
      << Vector(boxes[2].centre) << "\"/>\n";
  for (const int side : {1, -1}) {
    const std::string name = side > 0 ? "left" : "right";
    xml << "<body name=\"" << name << "\"><joint name=\"" << name << "\" type=\"slide\" axis=\"0 " << side
        << " 0\" limited=\"true\" range=\"0 " << half_travel << "\" damping=\"50\" armature=\"0.1\"/>"
        << "<geom name=\"" << name << "_finger\" type=\"box\" density=\"300\" size=\"" << Vector(0.5 * boxes[0].size)
        << "\" pos=\"0 " << side * 0.5 * gripper.finger_thickness_m << " 0\"/></body>\n";
  }
  xml << "</body>\n</worldbody>\n"
      << "<equality><weld body1=\"driver\" body2=\"gripper\" solref=\"0.005 1\"/></equality>\n"
      << "<contact><exclude body1=\"gripper\" body2=\"left\"/><exclude body1=\"gripper\" body2=\"right\"/>"
      << "<exclude body1=\"left\" body2=\"right\"/></contact>\n<actuator>\n";
  for (const char* name : {"left", "right"}) {
    xml << "<position name=\"" << name << "\" joint=\"" << name << "\" kp=\"2000\" ctrllimited=\"true\" ctrlrange=\"0 "
        << half_travel << "\" forcelimited=\"true\" forcerange=\"" << -options.grip_force_n << ' ' << options.grip_force_n
        << "\"/>\n";
  }
  xml << "</actuator>\n</mujoco>\n";
  return xml.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, ModelDeleter> LoadModel(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();  // large (its file table): not on the stack
  mj_defaultVFS(vfs.get());
  CHECK(mj_makeEmptyFileVFS(vfs.get(), "grasp.xml", static_cast<int>(xml.size())) == 0);
  const int file = mj_findFileVFS(vfs.get(), "grasp.xml");
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML("grasp.xml", vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
  return std::unique_ptr<mjModel, ModelDeleter>(model);
}

void SetDriver(mjData* d, const Rigid3d& pose) {
  for (int k = 0; k < 3; ++k) d->mocap_pos[k] = pose.translation[k];
  d->mocap_quat[0] = pose.rotation.w();
  d->mocap_quat[1] = pose.rotation.x();
  d->mocap_quat[2] = pose.rotation.y();
  d->mocap_quat[3] = pose.rotation.z();
}

Rigid3d Between(const Rigid3d& a, const Rigid3d& b, double t) {
  return Rigid3d(a.rotation.slerp(t, b.rotation), (1 - t) * a.translation + t * b.translation);
}

}  // namespace

GraspOutcome SimulateGrasp(const SimulatedScene& scene, int target, const Grasp& grasp, const GripperOptions& gripper,
                           const GraspSimulationOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK_OPTIONS(gripper);
  THROW_CHECK(target >= 0 && static_cast<std::size_t>(target) < scene.bodies.size());
  const auto model = LoadModel(SceneXml(scene, grasp, gripper, options));
  const mjModel* m = model.get();
  const std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  mjData* d = data.get();
  const int gripper_body = mj_name2id(m, mjOBJ_BODY, "gripper");
  const int left = mj_name2id(m, mjOBJ_JOINT, "left"), right = mj_name2id(m, mjOBJ_JOINT, "right");
  const int left_geom = mj_name2id(m, mjOBJ_GEOM, "left_finger"), right_geom = mj_name2id(m, mjOBJ_GEOM, "right_finger");
  const int target_body = mj_name2id(m, mjOBJ_BODY, ("body" + std::to_string(target)).c_str());
  const int target_geom = mj_name2id(m, mjOBJ_GEOM, ("geom" + std::to_string(target)).c_str());
  CHECK(gripper_body >= 0 && left >= 0 && right >= 0 && target_body >= 0 && target_geom >= 0);
  // The fingers open as the grasp opens them.
  const double half_open = 0.5 * grasp.opening;
  d->qpos[m->jnt_qposadr[left]] = d->qpos[m->jnt_qposadr[right]] = half_open;
  d->ctrl[0] = d->ctrl[1] = half_open;
  SetDriver(d, grasp.world_from_pre_grasp);
  mj_forward(m, d);
  const auto is_gripper = [&](int geom) {
    const int body = m->geom_bodyid[geom];
    return body == gripper_body || m->body_parentid[body] == gripper_body;
  };
  const auto steps = [&](double seconds) { return std::max(1, static_cast<int>(seconds / m->opt.timestep)); };

  // Approach: the gripper must touch nothing before it closes.
  const int approach = steps(options.approach_s);
  for (int s = 1; s <= approach; ++s) {
    SetDriver(d, Between(grasp.world_from_pre_grasp, grasp.world_from_gripper, static_cast<double>(s) / approach));
    mj_step(m, d);
    for (int c = 0; c < d->ncon; ++c) {
      if (is_gripper(d->contact[c].geom1) || is_gripper(d->contact[c].geom2)) return GraspOutcome::kCollision;
    }
  }
  // Close (the fingers' target moving in at a constant speed), then lift along the world's up and hold.
  for (int s = 1, n = steps(options.close_s); s <= n; ++s) {
    d->ctrl[0] = d->ctrl[1] = half_open * std::max(0.0, 1.0 - 2.0 * s / n);
    mj_step(m, d);
  }
  const Eigen::Vector3d up = scene.table.head<3>().normalized();
  const double start = up.dot(Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * target_body));
  const Rigid3d lifted(grasp.world_from_gripper.rotation, grasp.world_from_gripper.translation + options.lift_m * up);
  const int lift = steps(options.lift_s);
  for (int s = 1; s <= lift; ++s) {
    SetDriver(d, Between(grasp.world_from_gripper, lifted, static_cast<double>(s) / lift));
    mj_step(m, d);
  }
  for (int s = 0, n = steps(options.hold_s); s < n; ++s) mj_step(m, d);
  // MuJoCo resets a simulation whose accelerations blow up: a result of that would be no result.
  if (d->warning[mjWARN_BADQACC].number > 0) {
    throw std::runtime_error("MuJoCo: the simulation became unstable (simulation.timestep_s = " +
                             std::to_string(options.timestep_s) + ": try a smaller one)");
  }
  const double risen = up.dot(Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * target_body)) - start;
  bool left_touches = false, right_touches = false;
  for (int c = 0; c < d->ncon; ++c) {
    const int a = d->contact[c].geom1, b = d->contact[c].geom2;
    if (a != target_geom && b != target_geom) continue;
    left_touches |= a == left_geom || b == left_geom;
    right_touches |= a == right_geom || b == right_geom;
  }
  return risen > 0.8 * options.lift_m && left_touches && right_touches ? GraspOutcome::kHeld : GraspOutcome::kDropped;
}

}  // namespace mvf
