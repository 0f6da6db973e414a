#include "mvf/export/gltf_export.h"

#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>
#include <tiny_gltf.h>

#include "mvf/export/planner_exports.h"
#include "mvf/io/atomic_file.h"

namespace mvf {
namespace {

// Builds the one binary buffer of a .glb and the views and accessors into it.
class GltfBuilder {
 public:
  GltfBuilder() { model_.buffers.emplace_back(); }

  tinygltf::Model& model() { return model_; }

  // A buffer view of `bytes` (4-byte aligned), returns its index.
  int View(const void* bytes, std::size_t size, int target) {
    std::vector<unsigned char>& data = model_.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    data.insert(data.end(), static_cast<const unsigned char*>(bytes), static_cast<const unsigned char*>(bytes) + size);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  // An accessor of float vectors (positions get their bounds, as glTF requires).
  template <int N>
  int FloatAccessor(const std::vector<Eigen::Matrix<float, N, 1>>& values, bool bounds) {
    tinygltf::Accessor accessor;
    accessor.bufferView = View(values.data(), values.size() * sizeof(float) * N, TINYGLTF_TARGET_ARRAY_BUFFER);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = values.size();
    accessor.type = N == 2 ? TINYGLTF_TYPE_VEC2 : TINYGLTF_TYPE_VEC3;
    if (bounds) {
      Eigen::Matrix<float, N, 1> low = values[0], high = values[0];
      for (const auto& value : values) {
        low = low.cwiseMin(value);
        high = high.cwiseMax(value);
      }
      accessor.minValues.assign(low.data(), low.data() + N);
      accessor.maxValues.assign(high.data(), high.data() + N);
    }
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  int ColorAccessor(const std::vector<std::array<std::uint8_t, 3>>& colors) {
    tinygltf::Accessor accessor;
    // Each colour padded to 4 bytes: glTF aligns vertex attribute elements to 4.
    std::vector<std::uint8_t> padded(4 * colors.size(), 255);
    for (std::size_t i = 0; i < colors.size(); ++i) std::memcpy(&padded[4 * i], colors[i].data(), 3);
    accessor.bufferView = View(padded.data(), padded.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    model_.bufferViews.back().byteStride = 4;
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    accessor.normalized = true;
    accessor.count = colors.size();
    accessor.type = TINYGLTF_TYPE_VEC3;
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  int Material(const std::string& name, const Eigen::Vector3f& colour, const cv::Mat& texture) {
    tinygltf::Material material;
    material.name = name;
    material.pbrMetallicRoughness.metallicFactor = 0;
    material.pbrMetallicRoughness.roughnessFactor = 1;
    if (texture.empty()) {
      material.pbrMetallicRoughness.baseColorFactor = {colour.x(), colour.y(), colour.z(), 1.0};
    } else {
      std::vector<unsigned char> png;
      if (!cv::imencode(".png", texture, png)) throw std::runtime_error("glTF: cannot encode the texture of " + name);
      tinygltf::Image image;
      image.name = name;
      image.mimeType = "image/png";
      image.bufferView = View(png.data(), png.size(), 0);
      model_.images.push_back(image);
      tinygltf::Texture gltf_texture;
      gltf_texture.source = static_cast<int>(model_.images.size() - 1);
      model_.textures.push_back(gltf_texture);
      material.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(model_.textures.size() - 1);
    }
    model_.materials.push_back(material);
    return static_cast<int>(model_.materials.size() - 1);
  }

  // A mesh of `mesh` (in its own frame): corners unwelded (our texture coordinates are per
  // corner), one glTF primitive per material; `colour` for materials without texture when the
  // mesh has none of its own.
  int Mesh(const std::string& name, const TriangleMesh& mesh, const std::optional<Eigen::Vector3f>& colour, std::size_t* triangles) {
    tinygltf::Mesh gltf_mesh;
    gltf_mesh.name = name;
    const std::size_t materials = std::max<std::size_t>(1, mesh.materials.size());
    for (std::size_t m = 0; m < materials; ++m) {
      std::vector<Eigen::Vector3f> positions, normals;
      std::vector<Eigen::Vector2f> uvs;
      const bool textured = m < mesh.materials.size() && !mesh.materials[m].texture.empty() && mesh.triangle_uvs.size() == 3 * mesh.triangles.size();
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const std::size_t material = mesh.triangle_materials.empty() ? 0 : static_cast<std::size_t>(mesh.triangle_materials[t]);
        if (material != m) continue;
        const Eigen::Vector3i& triangle = mesh.triangles[t];
        const Eigen::Vector3f face = (mesh.vertices[triangle[1]] - mesh.vertices[triangle[0]])
                                         .cross(mesh.vertices[triangle[2]] - mesh.vertices[triangle[0]])
                                         .normalized();
        for (int c = 0; c < 3; ++c) {
          positions.push_back(mesh.vertices[triangle[c]]);
          Eigen::Vector3f normal = mesh.vertex_normals.size() == mesh.vertices.size() ? mesh.vertex_normals[triangle[c]] : face;
          if (!(normal.squaredNorm() > 0.5f)) normal = face.allFinite() ? face : Eigen::Vector3f::UnitZ();
          normals.push_back(normal.normalized());
          if (textured) {
            const Eigen::Vector2f& uv = mesh.triangle_uvs[3 * t + c];
            uvs.emplace_back(uv.x(), 1.0f - uv.y());  // OBJ's v up, glTF's v down
          }
        }
      }
      if (positions.empty()) continue;
      tinygltf::Primitive primitive;
      primitive.mode = TINYGLTF_MODE_TRIANGLES;
      primitive.attributes["POSITION"] = FloatAccessor<3>(positions, true);
      primitive.attributes["NORMAL"] = FloatAccessor<3>(normals, false);
      if (textured) primitive.attributes["TEXCOORD_0"] = FloatAccessor<2>(uvs, false);
      const Eigen::Vector3f diffuse = colour ? *colour : (m < mesh.materials.size() ? mesh.materials[m].diffuse : Eigen::Vector3f::Constant(0.8f));
      primitive.material = Material(name + "_" + std::to_string(m), diffuse, textured ? mesh.materials[m].texture : cv::Mat());
      gltf_mesh.primitives.push_back(primitive);
      *triangles += positions.size() / 3;
    }
    model_.meshes.push_back(gltf_mesh);
    return static_cast<int>(model_.meshes.size() - 1);
  }

  int Node(const std::string& name, int mesh, const Rigid3d& parent_from_node) {
    tinygltf::Node node;
    node.name = name;
    node.mesh = mesh;
    const Eigen::Quaterniond& q = parent_from_node.rotation;
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    node.translation = {parent_from_node.translation.x(), parent_from_node.translation.y(), parent_from_node.translation.z()};
    model_.nodes.push_back(node);
    return static_cast<int>(model_.nodes.size() - 1);
  }

 private:
  tinygltf::Model model_;
};

}  // namespace

GltfExportSummary WriteSceneGlb(const std::filesystem::path& path, const std::string& scene_name, const SceneModel& model,
                                const PointCloud& cloud, const std::vector<ObjectModel>& models, const GltfExportOptions& options) {
  GltfBuilder builder;
  GltfExportSummary summary;
  std::vector<int> children;
  if (const std::optional<Rigid3d> world_from_table = TableSlabPose(model, 0.02)) {
    const int mesh = builder.Mesh("table", MakeBoxMesh({1.0, 1.0, 0.02}), Eigen::Vector3f(0.6f, 0.5f, 0.4f), &summary.triangles);
    children.push_back(builder.Node("table", mesh, *world_from_table));
  }
  for (std::size_t i = 0; i < model.primitives.size(); ++i) {
    const Primitive& shape = model.primitives[i].shape;
    const std::string name = PrimitiveName(i);
    const bool cuboid = shape.type == Primitive::Type::kCuboid;
    const int mesh = builder.Mesh(name, cuboid ? MakeBoxMesh(shape.size) : MakeCylinderMesh(shape.radius(), shape.height(), 48),
                                  cuboid ? Eigen::Vector3f(0.95f, 0.55f, 0.1f) : Eigen::Vector3f(0.2f, 0.5f, 0.95f), &summary.triangles);
    children.push_back(builder.Node(name, mesh, shape.world_from_shape));
  }
  std::map<std::string, int> mesh_of_object;
  const std::vector<std::string> names = ObjectInstanceNames(model);
  for (std::size_t i = 0; i < model.objects.size(); ++i) {
    const SceneObject& object = model.objects[i];
    const ObjectModel* known = FindObjectModel(models, object.name);
    if (known == nullptr) {
      spdlog::warn("glTF: no model for known object '{}': left out", object.name);
      continue;
    }
    auto [mesh, inserted] = mesh_of_object.try_emplace(object.name, -1);
    if (inserted) mesh->second = builder.Mesh(object.name, known->mesh, std::nullopt, &summary.triangles);
    children.push_back(builder.Node(names[i], mesh->second, object.world_from_object));
  }
  if (!cloud.points.empty() && options.max_cloud_points > 0) {
    const std::size_t stride = (cloud.size() + options.max_cloud_points - 1) / options.max_cloud_points;
    std::vector<Eigen::Vector3f> points;
    std::vector<std::array<std::uint8_t, 3>> colors;
    for (std::size_t i = 0; i < cloud.size(); i += stride) {
      points.push_back(cloud.points[i]);
      std::array<std::uint8_t, 3> rgb{200, 200, 200};
      if (cloud.HasColors()) {
        for (int c = 0; c < 3; ++c) rgb[c] = static_cast<std::uint8_t>(std::clamp(cloud.colors[i][c], 0.0f, 1.0f) * 255.0f + 0.5f);
      }
      colors.push_back(rgb);
    }
    tinygltf::Mesh mesh;
    mesh.name = "point_cloud";
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_POINTS;
    primitive.attributes["POSITION"] = builder.FloatAccessor<3>(points, true);
    primitive.attributes["COLOR_0"] = builder.ColorAccessor(colors);
    mesh.primitives.push_back(primitive);
    builder.model().meshes.push_back(mesh);
    children.push_back(builder.Node("point_cloud", static_cast<int>(builder.model().meshes.size() - 1), Rigid3d()));
    summary.points = points.size();
  }
  // The root: glTF's y up from the robot's z up.
  const int root = builder.Node(scene_name.empty() ? "scene" : scene_name, -1,
                                Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(-0.5 * M_PI, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero()));
  tinygltf::Model& gltf = builder.model();
  gltf.nodes[root].children = children;
  tinygltf::Scene scene;
  scene.name = scene_name;
  scene.nodes = {root};
  gltf.scenes.push_back(scene);
  gltf.defaultScene = 0;
  gltf.asset.version = "2.0";
  gltf.asset.generator = "mvfusion";
  summary.nodes = gltf.nodes.size();
  summary.meshes = gltf.meshes.size();
  summary.textures = gltf.textures.size();
  std::ostringstream bytes;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&gltf, bytes, false, true)) throw std::runtime_error(path.string() + ": glTF could not be written");
  WriteFileAtomically(path, bytes.str());
  return summary;
}

}  // namespace mvf
