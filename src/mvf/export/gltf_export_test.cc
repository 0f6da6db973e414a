// The glTF export checked by the Khronos glTF validator (npm gltf-validator), read back by
// Python's json (the GLB's JSON chunk: every node by name at its pose, the cloud's points) and
// loaded in headless Chromium by three.js's GLTFLoader (export/testdata/gltf_check.js).
#include "mvf/export/gltf_export.h"


#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mvf/io/atomic_file.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

namespace fs = std::filesystem;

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

// A page with the bundled GLTFLoader check and the GLB as base64.
constexpr const char* kPage = R"PY(
import base64, sys
bundle, glb, page = sys.argv[1:4]
with open(page, "w") as f:
    f.write('<!DOCTYPE html><html><body><div id="status">loading</div><script id="glb" type="text/plain">')
    f.write(base64.b64encode(open(glb, "rb").read()).decode())
    f.write('</script><script>' + open(bundle).read() + '</script></body></html>')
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
      nlohmann::json::parse(testing::CommandOutput("node " + (fs::path(MVF_IMPORT_WRITERS) / "validate_gltf.mjs").string() + " " + file.string()));
  EXPECT_EQ(report["errors"], 0) << report["messages"].dump(1);
  EXPECT_EQ(report["warnings"], 0) << report["messages"].dump(1);

  WriteFileAtomically(dir.path() / "glb_json.py", kGlbJson);
  const nlohmann::json gltf = nlohmann::json::parse(testing::CommandOutput("/usr/bin/python3 " + (dir.path() / "glb_json.py").string() + " " + file.string()));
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

  // three.js loads it in a browser.
  ASSERT_EQ(std::system("command -v chromium >/dev/null"), 0) << "chromium not found: run scripts/setup";
  WriteFileAtomically(dir.path() / "page.py", kPage);
  const fs::path page = dir.path() / "page.html";
  ASSERT_EQ(std::system(("/usr/bin/python3 " + (dir.path() / "page.py").string() + " " + MVF_GLTF_CHECK + " " + file.string() + " " +
                         page.string()).c_str()),
            0);
  const std::string dom = testing::ChromiumDom(page, "--virtual-time-budget=5000", "<div id=\"status\">loading<");
  EXPECT_EQ(testing::DivText(dom, "status"), "ready: Cube,Cube_2,point_cloud,primitive_000,primitive_001,table; 5 meshes, 334 points")
      << dom.substr(0, 2000);
}

}  // namespace
}  // namespace mvf
