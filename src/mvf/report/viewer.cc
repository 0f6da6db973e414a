#include "mvf/report/viewer.h"

#include <algorithm>
#include <cstring>

#include <nlohmann/json.hpp>

#include <open3d/geometry/TriangleMesh.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/mesh_io.h"
#include "mvf/report/html.h"
#include "mvf/util/check.h"
#include "mvf/util/markup.h"
#include "mvf/util/options_json.h"
#include "mvf/util/text_table.h"

namespace mvf {

extern const char kViewerScript[];  // report/viewer/viewer.js with three.js, made by the build

MVF_DEFINE_OPTIONS_JSON(ViewerOptions, max_points, max_surface_triangles)

bool ViewerOptions::Check(std::string* why) const {
  return OptionChecks(why).Greater("max_points", max_points, 0u).Greater("max_surface_triangles", max_surface_triangles, 0u);
}

namespace {

template <typename T>
std::string Base64Of(const std::vector<T>& values) {
  return Base64(std::string_view(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)));
}

// The surface mesh as the page draws it: at most `max_triangles`, by Open3D's vertex clustering
// on cells sized from the mean edge (triangle count falls with the square of the cell).
nlohmann::json SurfaceJson(const TriangleMesh& surface, const std::vector<Eigen::Vector3f>& colors,
                           std::size_t max_triangles) {
  open3d::geometry::TriangleMesh mesh;
  for (const Eigen::Vector3f& v : surface.vertices) mesh.vertices_.push_back(v.cast<double>());
  mesh.triangles_ = surface.triangles;
  for (const Eigen::Vector3f& c : colors) mesh.vertex_colors_.push_back(c.cast<double>());
  for (int attempt = 0; attempt < 4 && mesh.triangles_.size() > max_triangles; ++attempt) {
    double edge = 0;
    for (const Eigen::Vector3i& t : mesh.triangles_) edge += (mesh.vertices_[t[0]] - mesh.vertices_[t[1]]).norm();
    edge /= static_cast<double>(mesh.triangles_.size());
    const double cell = 1.2 * edge * std::sqrt(static_cast<double>(mesh.triangles_.size()) / max_triangles);
    mesh = *mesh.SimplifyVertexClustering(cell, open3d::geometry::MeshBase::SimplificationContraction::Average);
  }
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
  std::vector<std::uint8_t> colours;
  for (const Eigen::Vector3d& v : mesh.vertices_) {
    positions.insert(positions.end(), {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())});
  }
  for (const Eigen::Vector3i& t : mesh.triangles_) {
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<std::uint32_t>(t[k]));
  }
  for (std::size_t i = 0; i < mesh.vertices_.size(); ++i) {
    const Eigen::Vector3d c = mesh.HasVertexColors() ? mesh.vertex_colors_[i] : Eigen::Vector3d::Constant(0.7);
    for (int k = 0; k < 3; ++k) colours.push_back(static_cast<std::uint8_t>(std::clamp(c[k], 0.0, 1.0) * 255.0 + 0.5));
  }
  return {{"positions", Base64Of(positions)}, {"indices", Base64Of(indices)}, {"colours", Base64Of(colours)},
          {"triangles", mesh.triangles_.size()}};
}

nlohmann::json MeshJson(const ViewerMesh& item) {
  std::vector<float> positions;
  positions.reserve(3 * item.mesh.vertices.size());
  for (const Eigen::Vector3f& v : item.mesh.vertices) positions.insert(positions.end(), {v.x(), v.y(), v.z()});
  std::vector<std::uint32_t> indices;
  indices.reserve(3 * item.mesh.triangles.size());
  for (const Eigen::Vector3i& t : item.mesh.triangles) {
    for (int c = 0; c < 3; ++c) indices.push_back(static_cast<std::uint32_t>(t[c]));
  }
  return {{"name", item.name},          {"layer", item.layer},
          {"colour", {item.colour.x(), item.colour.y(), item.colour.z()}},
          {"opacity", item.opacity},    {"wireframe", item.wireframe},
          {"positions", Base64Of(positions)}, {"indices", Base64Of(indices)}};
}

// The mean colour of a known object's materials (textures averaged), for its flat-shaded mesh.
Eigen::Vector3f MeanColour(const TriangleMesh& mesh) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (const Material& material : mesh.materials) {
    if (material.texture.empty()) {
      sum += material.diffuse;
    } else {
      const cv::Scalar bgr = cv::mean(material.texture);
      sum += Eigen::Vector3f(bgr[2], bgr[1], bgr[0]) / 255.0f;
    }
  }
  return mesh.materials.empty() ? Eigen::Vector3f::Constant(0.7f) : Eigen::Vector3f(sum / mesh.materials.size());
}

// Text that can sit inside an HTML <script> element: `</` cannot end it early.
std::string ScriptSafe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) {
    text.replace(at, 2, "<\\/");
  }
  return text;
}

}  // namespace

ViewerContent SceneViewerContent(const std::string& title, const SceneModel& model, PointCloud cloud,
                                 const std::vector<ObjectModel>& models, const CloudLabels* labels) {
  ViewerContent content;
  content.title = title;
  content.cloud = std::move(cloud);
  if (labels != nullptr && labels->label.size() == content.cloud.points.size()) content.labels = labels->label;
  for (const SceneFrame& frame : model.frames) content.world_from_camera.push_back(frame.world_from_camera);
  for (std::size_t k = 0; k < model.primitives.size(); ++k) {
    const Primitive& shape = model.primitives[k].shape;
    content.meshes.push_back({"primitive " + std::to_string(k) + " (" + std::string(PrimitiveTypeName(shape.type)) + ")",
                              "primitives", shape.ToMesh(), PrimitiveColour(shape.type), 0.85f, false});
  }
  for (const SceneObject& object : model.objects) {
    const ObjectModel* found = FindObjectModel(models, object.name);
    if (found == nullptr) continue;
    ViewerMesh item{object.name, "objects", {}, MeanColour(found->mesh), 1.0f, false};
    item.mesh.vertices = found->mesh.vertices;
    item.mesh.triangles = found->mesh.triangles;
    item.mesh.Transform(object.world_from_object);
    content.meshes.push_back(std::move(item));
  }
  return content;
}

void AddSurfaceMesh(const std::filesystem::path& file, ViewerContent* content) {
  content->surface = ReadMeshPly(file, &content->surface_colors);
}

void AddTruthSolids(const std::vector<Primitive>& solids, ViewerContent* content) {
  for (std::size_t k = 0; k < solids.size(); ++k) {
    content->meshes.push_back({"true solid " + std::to_string(k), "truth", solids[k].ToMesh(24),
                               Eigen::Vector3f(0.1f, 0.6f, 0.2f), 1.0f, true});
  }
}

void AddGrasps(const GraspPlan& plan, ViewerContent* content) {
  for (const ObjectGrasps& object : plan.objects) {
    if (object.grasps.empty()) continue;
    const Grasp& best = object.grasps.front();
    ViewerMesh item{"grasp of " + object.object + " (score " + FormatFixed(best.score(), 2) + ")", "grasps", {},
                    Eigen::Vector3f(0.6f, 0.1f, 0.6f), 1.0f, true};
    for (const GripperBox& box : GripperBoxes(plan.gripper, best.opening)) {
      TriangleMesh part = MakeBoxMesh(box.size);
      part.Transform(best.world_from_gripper * Rigid3d(Eigen::Quaterniond::Identity(), box.centre));
      AppendGeometry(part, &item.mesh);
    }
    content->meshes.push_back(std::move(item));
  }
}

void WriteViewerPage(const std::filesystem::path& path, const ViewerContent& content, const ViewerOptions& options) {
  THROW_CHECK_OPTIONS(options);
  nlohmann::json data = {{"title", content.title}, {"cameras", nlohmann::json::array()},
                         {"meshes", nlohmann::json::array()}};
  Eigen::AlignedBox3f bounds;  // of everything: sets the marker sizes
  Eigen::AlignedBox3f solids;  // the primitives and known objects
  const std::size_t n = content.cloud.points.size();
  if (n > 0) {
    const std::size_t step = (n + options.max_points - 1) / options.max_points;
    std::vector<float> positions;
    std::vector<std::uint8_t> colours, labels;
    const bool labelled = content.labels.size() == n;
    for (std::size_t i = 0; i < n; i += step) {
      if (labelled) labels.push_back(static_cast<std::uint8_t>(content.labels[i]));
      const Eigen::Vector3f& p = content.cloud.points[i];
      bounds.extend(p);
      positions.insert(positions.end(), {p.x(), p.y(), p.z()});
      const Eigen::Vector3f c = content.cloud.HasColors() ? content.cloud.colors[i] : Eigen::Vector3f::Constant(0.5f);
      for (int k = 0; k < 3; ++k) colours.push_back(static_cast<std::uint8_t>(std::clamp(c[k], 0.0f, 1.0f) * 255.0f + 0.5f));
    }
    data["cloud"] = {{"positions", Base64Of(positions)}, {"colours", Base64Of(colours)}};
    if (labelled) data["cloud"]["labels"] = Base64Of(labels);
  }
  if (!content.surface.triangles.empty()) {
    THROW_CHECK(content.surface_colors.empty() || content.surface_colors.size() == content.surface.vertices.size());
    for (const Eigen::Vector3f& v : content.surface.vertices) bounds.extend(v);
    data["surface"] = SurfaceJson(content.surface, content.surface_colors, options.max_surface_triangles);
  }
  for (const ViewerMesh& item : content.meshes) {
    for (const Eigen::Vector3f& v : item.mesh.vertices) {
      if (item.layer != "truth") solids.extend(v);
      bounds.extend(v);
    }
  }
  const Eigen::AlignedBox3f focus = SceneFocus(content.cloud, solids);  // what the first view frames
  for (const Rigid3d& camera : content.world_from_camera) {
    const Eigen::Vector3d centre = camera.translation, axis = camera.rotation * Eigen::Vector3d::UnitZ();
    bounds.extend(centre.cast<float>());
    data["cameras"].push_back({{"position", {centre.x(), centre.y(), centre.z()}}, {"axis", {axis.x(), axis.y(), axis.z()}}});
  }
  for (const ViewerMesh& item : content.meshes) data["meshes"].push_back(MeshJson(item));
  // Marker sizes: points of ~1/400 of the framed extent, camera arrows of ~1/25 of everything.
  const float extent = bounds.isEmpty() ? 1.0f : bounds.diagonal().norm();
  const float framed = focus.isEmpty() ? extent : focus.diagonal().norm();
  if (!focus.isEmpty()) {
    data["focus"] = {{"min", {focus.min().x(), focus.min().y(), focus.min().z()}},
                     {"max", {focus.max().x(), focus.max().y(), focus.max().z()}}};
  }
  data["point_size"] = framed / 400;
  data["camera_size"] = extent / 25;

  std::string page;
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>";
  page += EscapeMarkup(content.title);
  page +=
      "</title>\n<style>\n"
      "html, body { margin: 0; height: 100%; font: 14px sans-serif; }\n"
      "#mvf-canvas { width: 100%; height: 100%; display: block; }\n"
      "#mvf-panel { position: absolute; top: 8px; left: 8px; background: rgba(255,255,255,0.85); padding: 8px;"
      " border-radius: 4px; }\n"
      "#mvf-panel label { display: block; }\n#mvf-status { color: #666; font-size: 12px; }\n"
      "</style>\n</head>\n<body>\n<canvas id=\"mvf-canvas\"></canvas>\n<div id=\"mvf-panel\"><b id=\"mvf-title\"></b>"
      "<div id=\"mvf-layers\"></div><div id=\"mvf-status\">loading</div></div>\n"
      "<script id=\"mvf-scene\" type=\"application/json\">";
  page += ScriptSafe(data.dump());
  page += "</script>\n<script>\n";
  page += kViewerScript;
  page += "\n</script>\n</body>\n</html>\n";
  WriteFileAtomically(path, page);
}

}  // namespace mvf
