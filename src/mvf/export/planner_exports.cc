#include "mvf/export/planner_exports.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <octomap/OcTree.h>
#include <spdlog/spdlog.h>

#include "mvf/io/atomic_file.h"
#include "mvf/util/check.h"
#include "mvf/util/markup.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {

// MoveIt reads the name up to the end of the line; spaces would survive but confuse tools.
std::string SceneName(std::string name) {
  std::replace_if(name.begin(), name.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }, '_');
  return name.empty() ? "object" : name;
}

void WritePose(std::ostream& out, const Rigid3d& pose, const Eigen::Vector4d& colour) {
  const Eigen::Vector3d& t = pose.translation;
  const Eigen::Quaterniond& q = pose.rotation;
  out << t.x() << ' ' << t.y() << ' ' << t.z() << '\n'
      << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n'
      << colour[0] << ' ' << colour[1] << ' ' << colour[2] << ' ' << colour[3] << '\n';
}

// A link with one geometry as its visual and collision, and its fixed joint to `world`.
void WriteUrdfLink(std::ostream& out, const std::string& name, const std::string& geometry, const Rigid3d& world_from_link,
                   const Eigen::Vector4d& colour) {
  // URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll); Eigen's eulerAngles(2, 1, 0) returns (yaw, pitch, roll).
  const Eigen::Vector3d ypr = world_from_link.RotationMatrix().eulerAngles(2, 1, 0);
  const Eigen::Vector3d& t = world_from_link.translation;
  out << "  <link name=\"" << EscapeMarkup(name) << "\">\n";
  for (const char* element : {"visual", "collision"}) {
    out << "    <" << element << ">\n      <geometry>" << geometry << "</geometry>\n";
    if (std::string(element) == "visual") {
      out << "      <material name=\"" << EscapeMarkup(name) << "_material\"><color rgba=\"" << colour[0] << ' ' << colour[1] << ' ' << colour[2]
          << ' ' << colour[3] << "\"/></material>\n";
    }
    out << "    </" << element << ">\n";
  }
  out << "  </link>\n  <joint name=\"" << EscapeMarkup(name) << "_joint\" type=\"fixed\">\n    <parent link=\"world\"/>\n    <child link=\""
      << EscapeMarkup(name) << "\"/>\n    <origin xyz=\"" << t.x() << ' ' << t.y() << ' ' << t.z() << "\" rpy=\"" << ypr[2] << ' ' << ypr[1] << ' '
      << ypr[0] << "\"/>\n  </joint>\n";
}

}  // namespace

std::optional<Rigid3d> TableSlabPose(const SceneModel& model, double thickness) {
  if (!model.table_plane || model.frames.empty()) return std::nullopt;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const SceneFrame& frame : model.frames) centre += frame.world_from_camera.translation / static_cast<double>(model.frames.size());
  const Eigen::Vector3d normal = model.table_plane->head<3>();
  const Eigen::Vector3d on_plane = centre - (normal.dot(centre) + (*model.table_plane)[3]) * normal;
  return Rigid3d(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal), on_plane - 0.5 * thickness * normal);
}

void WriteSceneUrdf(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                    const Capture& capture) {
  std::ostringstream out;
  out.precision(17);
  out << "<?xml version=\"1.0\"?>\n<!-- The static scene mvfusion reconstructed (docs/formats.md, scene.urdf). -->\n"
      << "<robot name=\"" << EscapeMarkup(SceneName(scene_name)) << "\">\n  <link name=\"world\"/>\n";
  if (const std::optional<Rigid3d> world_from_table = TableSlabPose(model, 0.02)) {
    WriteUrdfLink(out, "table", "<box size=\"1 1 0.02\"/>", *world_from_table, {0.6, 0.5, 0.4, 1.0});
  }
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    const Primitive& shape = model.primitives[i].shape;
    const std::string name = PrimitiveName(i);
    std::ostringstream geometry;
    geometry.precision(17);
    if (shape.type == Primitive::Type::kCuboid) {
      geometry << "<box size=\"" << shape.size.x() << ' ' << shape.size.y() << ' ' << shape.size.z() << "\"/>";
      WriteUrdfLink(out, name, geometry.str(), shape.world_from_shape, {0.95, 0.55, 0.1, 1.0});
    } else {
      geometry << "<cylinder radius=\"" << shape.radius() << "\" length=\"" << shape.height() << "\"/>";
      WriteUrdfLink(out, name, geometry.str(), shape.world_from_shape, {0.2, 0.5, 0.95, 1.0});
    }
  }
  const std::vector<std::string> names = ObjectInstanceNames(model);
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const SceneObject& object = model.objects[i];
    const auto known = std::find_if(capture.objects.begin(), capture.objects.end(), [&](const KnownObject& o) { return o.name == object.name; });
    if (known == capture.objects.end()) {
      spdlog::warn("URDF: no mesh for known object '{}': left out", object.name);
      continue;
    }
    const std::string mesh = std::filesystem::absolute(capture.MeshPath(static_cast<std::size_t>(known - capture.objects.begin()))).lexically_normal().string();
    std::ostringstream geometry;
    geometry.precision(17);
    geometry << "<mesh filename=\"file://" << EscapeMarkup(mesh) << "\" scale=\"" << known->mesh_scale << ' ' << known->mesh_scale << ' '
             << known->mesh_scale << "\"/>";
    WriteUrdfLink(out, names[i], geometry.str(), object.world_from_object, {0.3, 0.8, 0.3, 1.0});
  }
  out << "</robot>\n";
  WriteFileAtomically(path, out.str());
}

void WriteMoveItScene(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                      const std::vector<ObjectModel>& models) {
  std::ostringstream out;
  out.precision(9);
  out << SceneName(scene_name) << '\n';
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    const Primitive& shape = model.primitives[i].shape;
    const std::string name = PrimitiveName(i);
    out << "* " << name << "\n1\n";
    if (shape.type == Primitive::Type::kCuboid) {
      out << "box\n" << shape.size.x() << ' ' << shape.size.y() << ' ' << shape.size.z() << '\n';
      WritePose(out, shape.world_from_shape, {0.95, 0.55, 0.1, 1.0});
    } else {
      out << "cylinder\n" << shape.radius() << ' ' << shape.height() << '\n';
      WritePose(out, shape.world_from_shape, {0.2, 0.5, 0.95, 1.0});
    }
  }
  const std::vector<std::string> names = ObjectInstanceNames(model);
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const SceneObject& object = model.objects[i];
    const ObjectModel* known = FindObjectModel(models, object.name);
    if (known == nullptr) {
      spdlog::warn("planning scene: no model for known object '{}': left out", object.name);
      continue;
    }
    out << "* " << names[i] << "\n1\nmesh\n" << known->mesh.vertices.size() << ' ' << known->mesh.triangles.size() << '\n';
    for (const Eigen::Vector3f& v : known->mesh.vertices) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (const Eigen::Vector3i& t : known->mesh.triangles) out << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
    WritePose(out, object.world_from_object, {0.3, 0.8, 0.3, 1.0});
  }
  out << ".\n";
  WriteFileAtomically(path, out.str());
}

MVF_DEFINE_OPTIONS_JSON(OctoMapOptions, resolution_m)

bool OctoMapOptions::Check(std::string* why) const {
  return OptionChecks(why).InOpenClosed("resolution_m", resolution_m, 0.001, 1.0);
}

std::size_t WriteOctoMap(const std::filesystem::path& path, const PointCloud& cloud, const SceneModel& model,
                         const std::vector<ObjectModel>& models, const OctoMapOptions& options) {
  THROW_CHECK_OPTIONS(options);
  const double res = options.resolution_m;
  octomap::OcTree tree(res);
  const auto occupy = [&](const Eigen::Vector3d& p) {
    tree.updateNode(octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())),
                    true, /*lazy_eval=*/true);
  };
  for (const Eigen::Vector3f& p : cloud.points) occupy(p.cast<double>());
  // Solids: a grid at half the leaf size through each one's volume.
  for (const ScenePrimitive& primitive : model.primitives) {
    const Primitive& shape = primitive.shape;
    const Eigen::Vector3d half = 0.5 * shape.size;
    const Eigen::Vector3i steps = (shape.size / (0.5 * res)).array().ceil().cast<int>().max(1);
    for (int i = 0; i <= steps.x(); ++i) {
      for (int j = 0; j <= steps.y(); ++j) {
        for (int k = 0; k <= steps.z(); ++k) {
          const Eigen::Vector3d p = -half + Eigen::Vector3d(shape.size.x() * i / steps.x(), shape.size.y() * j / steps.y(),
                                                            shape.size.z() * k / steps.z());
          if (shape.type == Primitive::Type::kCylinder && p.head<2>().norm() > shape.radius()) continue;
          occupy(shape.world_from_shape * p);
        }
      }
    }
  }
  // Known objects: their models' surfaces (every leaf that a triangle passes through).
  for (const SceneObject& object : model.objects) {
    const ObjectModel* known = FindObjectModel(models, object.name);
    if (known == nullptr) continue;
    Rng rng(1);
    for (const Eigen::Vector3f& p : SampleSurface(known->mesh, 0.5 * res, rng).points) {
      occupy(object.world_from_object * p.cast<double>());
    }
  }
  tree.updateInnerOccupancy();
  std::ostringstream bytes;
  if (!tree.writeBinary(bytes)) throw std::runtime_error(path.string() + ": OctoMap serialisation failed");
  WriteFileAtomically(path, bytes.str());
  std::size_t occupied = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) occupied += tree.isNodeOccupied(*it) ? 1 : 0;
  return occupied;
}

}  // namespace mvf
