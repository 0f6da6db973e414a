// The glTF export checked by the Khronos glTF validator (npm gltf-validator) and read back by
// Python's json (the GLB's JSON chunk): every node by name at its pose, the cloud's points.
#include "mvf/scene/gltf_export.h"

#include <cstdio>
#include <memory>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

std::string Output(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  std::string text;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe.get())) > 0;) text.append(buffer, n);
  return text;
}

// The JSON chunk of a GLB (header: magic, version, length; then chunk length, type, data).
constexpr const char* kGlbJson = R"PY(
import json, struct, sys
data = open(sys.argv[1], "rb").read()
magic, version, length = struct.unpack_from("<4sII", data, 0)
assert magic == b"glTF" and version == 2 and length == len(data)
chunk_length, chunk_type = struct.unpack_from("<I4s", data, 12)
assert chunk_type == b"JSON"
print(data[20:20 + chunk_length].decode())
)PY";

TEST(WriteSceneGlb, TheValidatorFindsNoErrorsAndEveryItemIsANode) {
  testing::ScopedTempDir dir;
  SceneModel model;
  model.table_plane = Eigen::Vector4d(0, 0, 1, 0);
  SceneFrame frame;
  frame.world_from_camera = Rigid3d({1, 0, 0, 0}, {0.0, 0.0, 0.5});
  model.frames.push_back(frame);
  model.primitives.push_back({Primitive::Cuboid(Rigid3d({1, 0, 0, 0}, {0.1, 0, 0.05}), {0.1, 0.06, 0.1}), 0.9, 5, ""});
  model.primitives.push_back({Primitive::Cylinder(Rigid3d::FromRotationVector({0.2, 0, 0}, {-0.1, 0, 0.06}), 0.03, 0.12), 0.8, 4, ""});
  // A textured known object, twice.
  TriangleMesh box = MakeBoxMesh({0.05, 0.05, 0.05});
  box.triangle_uvs.clear();
  for (std::size_t t = 0; t < box.triangles.size(); ++t) {
    box.triangle_uvs.insert(box.triangle_uvs.end(), {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}});
  }
  box.triangle_materials.clear();
  box.materials.resize(1);
  box.materials[0].texture = cv::Mat(8, 8, CV_8UC3, cv::Scalar(20, 120, 220));
  const std::vector<ObjectModel> models = {MakeObjectModel("Cube", box, Symmetry::kNone)};
  const Rigid3d cube_pose = Rigid3d::FromRotationVector({0, 0, 0.3}, {0, 0.15, 0.025});
  model.objects.push_back({"Cube", cube_pose, 0.7, 12});
  model.objects.push_back({"Cube", Rigid3d({1, 0, 0, 0}, {0, -0.15, 0.025}), 0.6, 9});
  PointCloud cloud;
  for (int i = 0; i < 1000; ++i) {
    cloud.points.emplace_back(0.001f * i, 0.0f, 0.01f);
    cloud.colors.emplace_back(0.5f, 0.25f, 1.0f);
  }
  GltfExportOptions options;
  options.max_cloud_points = 400;
  const fs::path file = dir.path() / "scene.glb";
  const GltfExportSummary summary = WriteSceneGlb(file, "tabletop", model, cloud, models, options);
  EXPECT_EQ(summary.points, 334u);  // every third point
  EXPECT_EQ(summary.textures, 1u);

  const nlohmann::json report =
      nlohmann::json::parse(Output("node " + (fs::path(MVF_IMPORT_WRITERS) / "validate_gltf.mjs").string() + " " + file.string()));
  EXPECT_EQ(report["errors"], 0) << report["messages"].dump(1);
  EXPECT_EQ(report["warnings"], 0) << report["messages"].dump(1);

  WriteFileAtomically(dir.path() / "glb_json.py", kGlbJson);
  const nlohmann::json gltf = nlohmann::json::parse(Output("/usr/bin/python3 " + (dir.path() / "glb_json.py").string() + " " + file.string()));
  ASSERT_EQ(gltf["scenes"].size(), 1u);
  const nlohmann::json& root = gltf["nodes"][gltf["scenes"][0]["nodes"][0].get<int>()];
  EXPECT_EQ(root["name"], "tabletop");
  EXPECT_NEAR(root["rotation"][0].get<double>(), -std::sqrt(0.5), 1e-12);  // z up to y up
  std::map<std::string, nlohmann::json> nodes;
  for (int child : root["children"]) nodes[gltf["nodes"][child]["name"]] = gltf["nodes"][child];
  for (const char* name : {"table", "primitive_000", "primitive_001", "Cube", "Cube_2", "point_cloud"}) {
    EXPECT_EQ(nodes.count(name), 1u) << name;
  }
  EXPECT_EQ(nodes["Cube"]["translation"][1].get<double>(), 0.15);
  EXPECT_NEAR(nodes["Cube"]["rotation"][2].get<double>(), cube_pose.rotation.z(), 1e-15);
  EXPECT_EQ(nodes["Cube"]["mesh"], nodes["Cube_2"]["mesh"]);  // one mesh, two instances
  const nlohmann::json& points = gltf["meshes"][nodes["point_cloud"]["mesh"].get<int>()]["primitives"][0];
  EXPECT_EQ(points["mode"], 0);
  EXPECT_EQ(gltf["accessors"][points["attributes"]["POSITION"].get<int>()]["count"], 334);
}

}  // namespace
}  // namespace mvf
