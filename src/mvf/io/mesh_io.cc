#include "mvf/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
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

// The header of a PLY as CheckPlyStructure reads it.
struct PlyProperty {
  std::string name;
  int size = 0;            // scalar (or list item) size in bytes
  int count_size = 0;      // list count size; 0 for a scalar
  bool is_signed = false;  // the scalar (or list item) type is signed
  bool index = false;      // vertex_indices / vertex_index of the face element
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  std::size_t body = 0;  // offset of the first byte after the header
};

struct PlyType {
  int size = 0;  // bytes
  bool is_signed = false;
  bool integer = false;
};

// A PLY type by name; nullopt for a name that is no type.
std::optional<PlyType> FindPlyType(const std::string& name) {
  static const std::vector<std::pair<std::string, PlyType>> kTypes = {
      {"char", {1, true, true}},      {"int8", {1, true, true}},     {"uchar", {1, false, true}},
      {"uint8", {1, false, true}},    {"short", {2, true, true}},    {"int16", {2, true, true}},
      {"ushort", {2, false, true}},   {"uint16", {2, false, true}},  {"int", {4, true, true}},
      {"int32", {4, true, true}},     {"uint", {4, false, true}},    {"uint32", {4, false, true}},
      {"float", {4, true, false}},    {"float32", {4, true, false}}, {"double", {8, true, false}},
      {"float64", {8, true, false}}};
  for (const auto& [type_name, type] : kTypes) {
    if (type_name == name) return type;
  }
  return std::nullopt;
}

// Reads a PLY header line by line, as the format defines it, and fails on any line it does not
// understand: Open3D's reader (rply) reads the header word by word and, given a header like
// "property end_header" (found by fuzz/ply_fuzzer), reads the body into the wrong properties
// and writes past its arrays. Exporters write one keyword line each, so nothing real is refused.
PlyHeader ReadPlyHeader(const std::filesystem::path& path, const std::string& data) {
  PlyHeader header;
  std::size_t at = 0;
  for (int number = 1;; ++number) {
    const std::size_t end = data.find('\n', at);
    if (end == std::string::npos) Fail(path, "PLY header has no end_header line");
    std::string line = data.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream stream(line);
    std::vector<std::string> words;
    for (std::string word; stream >> word;) words.push_back(word);
    const auto bad = [&](const std::string& problem) {
      Fail(path, "PLY header line " + std::to_string(number) + " ('" + line.substr(0, 80) + "'): " + problem);
    };
    if (number == 1) {
      if (line != "ply") Fail(path, "not a PLY file (the first line is not 'ply')");
      continue;
    }
    if (words.empty()) bad("empty line");
    const std::string& keyword = words[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (words.size() != 1) bad("text after end_header");
      if (header.format.empty()) bad("no format line before end_header");
      header.body = at;
      return header;
    }
    if (keyword == "format") {
      if (words.size() != 3 || !header.format.empty() || !header.elements.empty()) bad("misplaced or malformed format line");
      if (words[1] != "ascii" && words[1] != "binary_little_endian" && words[1] != "binary_big_endian") {
        bad("unknown format '" + words[1] + "'");
      }
      header.format = words[1];
    } else if (keyword == "element") {
      PlyElement element;
      if (words.size() != 3) bad("expected 'element NAME COUNT'");
      element.name = words[1];
      const auto [end_of_count, error] =
          std::from_chars(words[2].data(), words[2].data() + words[2].size(), element.count);
      if (error != std::errc() || end_of_count != words[2].data() + words[2].size()) bad("the element count is not a count");
      for (const PlyElement& other : header.elements) {
        if (other.name == element.name) bad("a second element '" + element.name + "'");
      }
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) bad("a property before any element");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      std::optional<PlyType> item;
      if (words.size() == 5 && words[1] == "list") {
        const std::optional<PlyType> count = FindPlyType(words[2]);
        item = FindPlyType(words[3]);
        if (!count || !count->integer || !item) bad("unknown list type or a non-integer count type");
        property.count_size = count->size;
        property.name = words[4];
      } else if (words.size() == 3) {
        item = FindPlyType(words[1]);
        if (!item) bad("unknown type '" + words[1] + "'");
        property.name = words[2];
      } else {
        bad("expected 'property TYPE NAME' or 'property list COUNT_TYPE ITEM_TYPE NAME'");
      }
      property.size = item->size;
      property.is_signed = item->is_signed;
      for (const PlyProperty& other : element.properties) {
        if (other.name == property.name) bad("a second property '" + property.name + "'");
      }
      const bool is_list = property.count_size > 0;
      property.index = element.name == "face" && (property.name == "vertex_indices" || property.name == "vertex_index");
      if (property.index && (!is_list || !item->integer)) bad("face indices must be a list of integers");
      static const std::vector<std::string> kVertexScalars = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"};
      if (element.name == "vertex" && is_list &&
          std::find(kVertexScalars.begin(), kVertexScalars.end(), property.name) != kVertexScalars.end()) {
        bad("vertex property '" + property.name + "' must be a scalar");
      }
      element.properties.push_back(property);
    } else {
      bad("unknown keyword '" + keyword + "'");
    }
  }
}

// Checks a PLY's structure before Open3D reads it: Open3D 0.16 (rply underneath) crashes on a face
// of fewer than three corners and on headers it misreads (both found by fuzz/ply_fuzzer), reads
// face indices past the vertex list and trusts element counts that the file is far too short to
// hold. Reads the header strictly (ReadPlyHeader), walks the elements as it declares them (ASCII
// tokens or binary items of either byte order) and fails naming the file and the problem. No
// library in Debian reads PLY with these checks.
void CheckPlyStructure(const std::filesystem::path& path) {
  const std::string data = ReadFileToString(path);
  const PlyHeader header = ReadPlyHeader(path, data);
  const bool ascii = header.format == "ascii";
  const bool big_endian = header.format == "binary_big_endian";
  std::uint64_t num_vertices = 0;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex") num_vertices = element.count;
  }
  // Every item takes at least one byte per scalar: a count beyond the file's size is a lie.
  std::size_t at = header.body;
  const auto fail_short = [&](const PlyElement& element) {
    Fail(path, "PLY element '" + element.name + "' of " + std::to_string(element.count) + " items is cut short");
  };
  // Binary: reads an unsigned or signed integer, or skips a value, of `size` bytes.
  const auto read_integer = [&](int size, bool is_signed, const PlyElement& element) -> std::int64_t {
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
  const auto next_token = [&](const PlyElement& element) -> std::string_view {
    while (at < data.size() && std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    const std::size_t start = at;
    while (at < data.size() && !std::isspace(static_cast<unsigned char>(data[at]))) ++at;
    if (start == at) fail_short(element);
    return std::string_view(data).substr(start, at - start);
  };
  const auto check_index = [&](double index, std::uint64_t item) {
    if (!(index >= 0 && index < static_cast<double>(num_vertices))) {
      // As a double: an index may be any number (1e300, nan), which no integer type holds.
      std::ostringstream text;
      text << std::setprecision(17) << index;
      Fail(path, "PLY face " + std::to_string(item) + " has vertex index " + text.str() + " outside the " +
                     std::to_string(num_vertices) + " vertices");
    }
  };
  // Open3D's ear clipping reads the first corner of every face: a face needs three.
  const auto check_corners = [&](std::uint64_t corners, std::uint64_t item) {
    if (corners < 3) Fail(path, "PLY face " + std::to_string(item) + " has " + std::to_string(corners) + " corners");
  };
  for (const PlyElement& element : header.elements) {
    if (element.count > data.size() - std::min(at, data.size())) fail_short(element);
    for (std::uint64_t item = 0; item < element.count; ++item) {
      for (const PlyProperty& property : element.properties) {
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

// A PLY mesh's vertices and triangles, checked, and its per-vertex colours (empty without).
TriangleMesh ReadPlyGeometry(const std::filesystem::path& path, std::vector<Eigen::Vector3f>* vertex_colors) {
  CheckPlyStructure(path);
  open3d::geometry::TriangleMesh source;
  if (!open3d::io::ReadTriangleMesh(path.string(), source)) Fail(path, "cannot parse PLY mesh");
  TriangleMesh mesh;
  for (const Eigen::Vector3d& v : source.vertices_) mesh.vertices.push_back(v.cast<float>());
  mesh.triangles = source.triangles_;
  ValidateMesh(path, mesh);
  vertex_colors->clear();
  for (const Eigen::Vector3d& c : source.vertex_colors_) vertex_colors->push_back(c.cast<float>());
  return mesh;
}

TriangleMesh ReadPlyMesh(const std::filesystem::path& path) {
  std::vector<Eigen::Vector3f> colors;
  TriangleMesh mesh = ReadPlyGeometry(path, &colors);
  Material material;
  if (!colors.empty()) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& c : colors) mean += c.cast<double>();
    material.diffuse = (mean / static_cast<double>(colors.size())).cast<float>();
  }
  mesh.materials.push_back(std::move(material));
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

TriangleMesh ReadMeshPly(const std::filesystem::path& path, std::vector<Eigen::Vector3f>* vertex_colors) {
  if (!std::filesystem::is_regular_file(path)) Fail(path, "mesh file not found");
  return ReadPlyGeometry(path, vertex_colors);
}

void WriteMeshPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                  const std::vector<Eigen::Vector3f>& vertex_colors) {
  THROW_CHECK_MSG(!mesh.triangles.empty(), << path.string() << ": cannot write a mesh without triangles");
  THROW_CHECK(vertex_colors.empty() || vertex_colors.size() == mesh.vertices.size());
  open3d::geometry::TriangleMesh target;
  for (const Eigen::Vector3f& v : mesh.vertices) target.vertices_.push_back(v.cast<double>());
  for (const Eigen::Vector3i& t : mesh.triangles) target.triangles_.push_back(t);
  for (const Eigen::Vector3f& c : vertex_colors) target.vertex_colors_.push_back(c.cast<double>());
  if (mesh.vertex_normals.size() == mesh.vertices.size()) {
    for (const Eigen::Vector3f& n : mesh.vertex_normals) target.vertex_normals_.push_back(n.cast<double>());
  } else {
    target.ComputeVertexNormals();
  }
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
