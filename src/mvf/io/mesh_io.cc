#include "mvf/io/mesh_io.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <utility>

#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/PointCloudIO.h>
#include <open3d/io/TriangleMeshIO.h>
#include <opencv2/imgcodecs.hpp>
#include <tiny_obj_loader.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"
#include "mvf/util/check.h"

namespace mvf {

namespace {

[[noreturn]] void Fail(const std::filesystem::path& path, const std::string& problem) {
  throw std::runtime_error(path.string() + ": " + problem);
}

void ComputeVertexNormals(TriangleMesh& mesh) {
  mesh.vertex_normals.assign(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                                  .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (int c = 0; c < 3; ++c) mesh.vertex_normals[t[c]] += n;
  }
  for (Eigen::Vector3f& n : mesh.vertex_normals) {
    const float norm = n.norm();
    n = norm > 0 ? Eigen::Vector3f(n / norm) : Eigen::Vector3f::UnitZ();
  }
}

void ValidateMesh(const std::filesystem::path& path, const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) Fail(path, "mesh has no triangles");
  for (const Eigen::Vector3f& v : mesh.vertices) {
    if (!v.allFinite()) Fail(path, "mesh has a non-finite vertex coordinate");
  }
  const int n = static_cast<int>(mesh.vertices.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    if ((t.array() < 0).any() || (t.array() >= n).any()) Fail(path, "face index out of range");
  }
}

TriangleMesh ReadObj(const std::filesystem::path& path) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path.string(), config)) {
    Fail(path, "cannot parse OBJ: " + reader.Error());
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  TriangleMesh mesh;
  mesh.vertices.reserve(attrib.vertices.size() / 3);
  for (std::size_t i = 0; i + 2 < attrib.vertices.size(); i += 3) {
    mesh.vertices.emplace_back(attrib.vertices[i], attrib.vertices[i + 1], attrib.vertices[i + 2]);
  }
  for (const tinyobj::material_t& m : reader.GetMaterials()) {
    Material material;
    material.name = m.name;
    material.diffuse = Eigen::Vector3f(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
    if (!m.diffuse_texname.empty()) {
      material.texture = ReadColorImage(path.parent_path() / m.diffuse_texname);
    }
    mesh.materials.push_back(std::move(material));
  }
  if (mesh.materials.empty()) mesh.materials.emplace_back();
  bool all_uvs = !attrib.texcoords.empty();
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const std::vector<tinyobj::index_t>& indices = shape.mesh.indices;
    for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
      if (shape.mesh.num_face_vertices[f] != 3) Fail(path, "face is not a triangle");
      Eigen::Vector3i triangle;
      for (int c = 0; c < 3; ++c) {
        const tinyobj::index_t& index = indices[3 * f + c];
        triangle[c] = index.vertex_index;
        const int uv = index.texcoord_index;
        if (uv < 0 || 2 * static_cast<std::size_t>(uv) + 1 >= attrib.texcoords.size()) {
          all_uvs = false;
        } else if (all_uvs) {
          mesh.triangle_uvs.emplace_back(attrib.texcoords[2 * uv], attrib.texcoords[2 * uv + 1]);
        }
      }
      mesh.triangles.push_back(triangle);
      const int material = shape.mesh.material_ids.empty() ? 0 : shape.mesh.material_ids[f];
      mesh.triangle_materials.push_back(
          material >= 0 && material < static_cast<int>(mesh.materials.size()) ? material : 0);
    }
  }
  if (!all_uvs) mesh.triangle_uvs.clear();
  ValidateMesh(path, mesh);
  ComputeVertexNormals(mesh);
  return mesh;
}

// Checks a PLY's structure before Open3D reads it: Open3D 0.16 (rply underneath) crashes on a face
// of fewer than three corners (found by fuzz/ply_fuzzer), reads face indices past the vertex list
// and trusts element counts that the file is far too short to hold. Walks the elements as the header declares them (ASCII tokens
// or binary items of either byte order) and fails naming the file and the problem. A header it
// cannot follow is left to Open3D's own error. No library in Debian reads PLY with these checks.
void CheckPlyStructure(const std::filesystem::path& path) {
  const std::string data = ReadFileToString(path);
  const std::size_t header_end = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || header_end == std::string::npos) return;
  std::size_t body = data.find('\n', header_end);
  if (body == std::string::npos) Fail(path, "PLY ends at its header");
  ++body;
  struct Property {
    int size = 0;            // scalar (or list item) size in bytes
    int count_size = 0;      // list count size; 0 for a scalar
    bool integer = false;    // the item type is an integer type
    bool is_signed = false;
    bool index = false;      // vertex_indices / vertex_index of the face element
  };
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> properties;
  };
  const auto type_size = [](const std::string& type, bool* integer, bool* is_signed) {
    static const std::vector<std::tuple<std::string, int, bool, bool>> kTypes = {
        {"char", 1, true, true},     {"int8", 1, true, true},    {"uchar", 1, true, false}, {"uint8", 1, true, false},
        {"short", 2, true, true},    {"int16", 2, true, true},   {"ushort", 2, true, false}, {"uint16", 2, true, false},
        {"int", 4, true, true},      {"int32", 4, true, true},   {"uint", 4, true, false},  {"uint32", 4, true, false},
        {"float", 4, false, true},   {"float32", 4, false, true}, {"double", 8, false, true}, {"float64", 8, false, true}};
    for (const auto& [name, size, is_integer, signed_type] : kTypes) {
      if (name == type) {
        *integer = is_integer;
        *is_signed = signed_type;
        return size;
      }
    }
    return 0;
  };
  std::istringstream header(data.substr(0, header_end));
  std::string format;
  std::vector<Element> elements;
  for (std::string line; std::getline(header, line);) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      words >> format;
    } else if (keyword == "element") {
      Element element;
      if (!(words >> element.name >> element.count)) return;
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty()) return;
      std::string type, name;
      Property property;
      bool unused_integer, unused_signed;
      if (!(words >> type)) return;
      if (type == "list") {
        std::string count_type, item_type;
        if (!(words >> count_type >> item_type >> name)) return;
        property.count_size = type_size(count_type, &unused_integer, &unused_signed);
        property.size = type_size(item_type, &property.integer, &property.is_signed);
        if (property.count_size == 0 || property.size == 0 || !unused_integer) return;
      } else {
        if (!(words >> name)) return;
        property.size = type_size(type, &property.integer, &property.is_signed);
        if (property.size == 0) return;
      }
      property.index = elements.back().name == "face" && (name == "vertex_indices" || name == "vertex_index");
      elements.back().properties.push_back(property);
    }
  }
  const bool ascii = format == "ascii";
  const bool big_endian = format == "binary_big_endian";
  if (!ascii && !big_endian && format != "binary_little_endian") return;
  std::uint64_t num_vertices = 0;
  for (const Element& element : elements) {
    if (element.name == "vertex") num_vertices = element.count;
  }
  // Every item takes at least one byte per scalar: a count beyond the file's size is a lie.
  std::size_t at = body;
  const auto fail_short = [&](const Element& element) {
    Fail(path, "PLY element '" + element.name + "' of " + std::to_string(element.count) + " items is cut short");
  };
  // Binary: reads an unsigned or signed integer, or skips a value, of `size` bytes.
  const auto read_integer = [&](int size, bool is_signed, const Element& element) -> std::int64_t {
    if (at + size > data.size()) fail_short(element);
    std::uint64_t value = 0;
    for (int b = 0; b < size; ++b) {
      const std::uint64_t byte = static_cast<unsigned char>(data[at + (big_endian ? b : size - 1 - b)]);
      value = (value << 8) | byte;
    }
    at += size;
    if (is_signed && size < 8 && (value >> (8 * size - 1)) != 0) return static_cast<std::int64_t>(value) - (std::int64_t{1} << (8 * size));
    return static_cast<std::int64_t>(value);
  };
  // ASCII: the next whitespace-separated token.
  const auto next_token = [&](const Element& element) -> std::string_view {
    while (at < data.size() && std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    const std::size_t start = at;
    while (at < data.size() && !std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    if (start == at) fail_short(element);
    return std::string_view(data).substr(start, at - start);
  };
  const auto check_index = [&](double index, std::uint64_t item) {
    if (!(index >= 0 && index < static_cast<double>(num_vertices))) {
      Fail(path, "PLY face " + std::to_string(item) + " has vertex index " + std::to_string(static_cast<long long>(index)) +
                     " outside the " + std::to_string(num_vertices) + " vertices");
    }
  };
  // Open3D's ear clipping reads the first corner of every face: a face needs three.
  const auto check_corners = [&](std::uint64_t corners, std::uint64_t item) {
    if (corners < 3) Fail(path, "PLY face " + std::to_string(item) + " has " + std::to_string(corners) + " corners");
  };
  for (const Element& element : elements) {
    if (element.count > data.size() - std::min(at, data.size())) fail_short(element);
    for (std::uint64_t item = 0; item < element.count; ++item) {
      for (const Property& property : element.properties) {
        if (ascii) {
          std::uint64_t count = 1;
          if (property.count_size > 0) {
            const std::string_view token = next_token(element);
            count = std::strtoull(std::string(token).c_str(), nullptr, 10);
          }
          if (property.index) check_corners(count, item);
          for (std::uint64_t k = 0; k < count; ++k) {
            const std::string_view token = next_token(element);
            if (property.index) check_index(std::strtod(std::string(token).c_str(), nullptr), item);
          }
        } else if (property.count_size > 0) {
          const std::int64_t count = read_integer(property.count_size, false, element);
          if (property.index) check_corners(count, item);
          for (std::int64_t k = 0; k < count; ++k) {
            const std::int64_t value = read_integer(property.size, property.is_signed, element);
            if (property.index) check_index(static_cast<double>(value), item);
          }
        } else {
          if (at + property.size > data.size()) fail_short(element);
          at += property.size;
        }
      }
    }
  }
}

TriangleMesh ReadPlyMesh(const std::filesystem::path& path) {
  CheckPlyStructure(path);
  open3d::geometry::TriangleMesh source;
  if (!open3d::io::ReadTriangleMesh(path.string(), source)) Fail(path, "cannot parse PLY mesh");
  TriangleMesh mesh;
  for (const Eigen::Vector3d& v : source.vertices_) mesh.vertices.push_back(v.cast<float>());
  mesh.triangles = source.triangles_;
  Material material;
  if (source.HasVertexColors()) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& c : source.vertex_colors_) mean += c;
    material.diffuse = (mean / static_cast<double>(source.vertex_colors_.size())).cast<float>();
  }
  mesh.materials.push_back(std::move(material));
  ValidateMesh(path, mesh);
  ComputeVertexNormals(mesh);
  return mesh;
}

using MeshReader = std::function<TriangleMesh(const std::filesystem::path&)>;

const std::vector<std::pair<std::string, MeshReader>>& MeshReaders() {
  static const std::vector<std::pair<std::string, MeshReader>> readers = {
      {".obj", ReadObj}, {".ply", ReadPlyMesh}};
  return readers;
}

}  // namespace

TriangleMesh ReadMesh(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) Fail(path, "mesh file not found");
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& [known, reader] : MeshReaders()) {
    if (extension == known) return reader(path);
  }
  Fail(path, "unknown mesh format '" + extension + "' (expected .obj or .ply)");
}

void WriteObj(const std::filesystem::path& path, const TriangleMesh& mesh) {
  const std::string stem = path.stem().string();
  const bool textured = !mesh.materials.empty() && !mesh.materials[0].texture.empty();
  std::ostringstream mtl;
  mtl << "newmtl material_0\n";
  const Eigen::Vector3f diffuse =
      mesh.materials.empty() ? Eigen::Vector3f::Constant(0.8f) : mesh.materials[0].diffuse;
  mtl << "Kd " << diffuse.x() << " " << diffuse.y() << " " << diffuse.z() << "\n";
  if (textured) mtl << "map_Kd " << stem << ".png\n";
  std::ostringstream obj;
  obj.precision(9);
  obj << "# written by mvfusion\nmtllib " << stem << ".mtl\nusemtl material_0\n";
  for (const Eigen::Vector3f& v : mesh.vertices) obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const Eigen::Vector3f& n : mesh.vertex_normals) obj << "vn " << n.x() << " " << n.y() << " " << n.z() << "\n";
  const bool uvs = mesh.HasUvs();
  for (const Eigen::Vector2f& uv : mesh.triangle_uvs) obj << "vt " << uv.x() << " " << uv.y() << "\n";
  const bool normals = mesh.vertex_normals.size() == mesh.vertices.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    obj << "f";
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.triangles[t][c] + 1;
      obj << " " << v;
      if (uvs || normals) obj << "/";
      if (uvs) obj << 3 * t + c + 1;
      if (normals) obj << "/" << v;
    }
    obj << "\n";
  }
  if (textured) {
    WriteImage(path.parent_path() / (stem + ".png"), mesh.materials[0].texture);
  }
  WriteFileAtomically(path.parent_path() / (stem + ".mtl"), mtl.str());
  WriteFileAtomically(path, obj.str());
}

void WriteMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                  const std::vector<Eigen::Vector3f>& vertex_colors) {
  THROW_CHECK_MSG(!mesh.triangles.empty(), << path.string() << ": cannot write a mesh without triangles");
  THROW_CHECK(vertex_colors.empty() || vertex_colors.size() == mesh.vertices.size());
  open3d::geometry::TriangleMesh target;
  for (const Eigen::Vector3f& v : mesh.vertices) target.vertices_.push_back(v.cast<double>());
  for (const Eigen::Vector3i& t : mesh.triangles) target.triangles_.push_back(t);
  for (const Eigen::Vector3f& c : vertex_colors) target.vertex_colors_.push_back(c.cast<double>());
  target.ComputeVertexNormals();
  WriteViaTemporary(path, [&target](const std::filesystem::path& temporary) {
    return open3d::io::WriteTriangleMesh(temporary.string(), target, /*write_ascii=*/false, /*compressed=*/false,
                                         /*write_vertex_normals=*/true, /*write_vertex_colors=*/target.HasVertexColors(),
                                         /*write_triangle_uvs=*/false, /*print_progress=*/false);
  });
}

void WritePointCloudPly(const std::filesystem::path& path, const PointCloud& cloud) {
  THROW_CHECK_MSG(!cloud.points.empty(), << path.string() << ": cannot write an empty point cloud");
  open3d::geometry::PointCloud target;
  target.points_.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) target.points_.push_back(p.cast<double>());
  if (cloud.HasColors()) {
    for (const Eigen::Vector3f& c : cloud.colors) target.colors_.push_back(c.cast<double>());
  }
  if (cloud.HasNormals()) {
    for (const Eigen::Vector3f& n : cloud.normals) target.normals_.push_back(n.cast<double>());
  }
  WriteViaTemporary(path, [&target](const std::filesystem::path& temporary) {
    return open3d::io::WritePointCloud(temporary.string(), target,
                                       open3d::io::WritePointCloudOption());
  });
}

PointCloud ReadPointCloudPly(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) Fail(path, "point cloud file not found");
  CheckPlyStructure(path);
  open3d::geometry::PointCloud source;
  open3d::io::ReadPointCloudOption options;
  options.format = "ply";
  if (!open3d::io::ReadPointCloud(path.string(), source, options)) {
    Fail(path, "cannot parse PLY point cloud");
  }
  PointCloud cloud;
  for (const Eigen::Vector3d& p : source.points_) {
    if (!p.allFinite()) Fail(path, "point cloud has a non-finite coordinate");
    cloud.points.push_back(p.cast<float>());
  }
  for (const Eigen::Vector3d& c : source.colors_) cloud.colors.push_back(c.cast<float>());
  for (const Eigen::Vector3d& n : source.normals_) cloud.normals.push_back(n.cast<float>());
  return cloud;
}

}  // namespace mvf
