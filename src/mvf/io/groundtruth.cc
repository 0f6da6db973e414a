#include "mvf/io/groundtruth.h"

#include <algorithm>

#include <cstdio>

#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"

namespace mvf {

std::filesystem::path TrueDepthPath(const std::filesystem::path& capture_folder, std::size_t frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", frame);
  return capture_folder / "truth/depth" / name;
}

std::vector<std::vector<int>> ReadTrueVisiblePixels(const std::filesystem::path& capture_folder) {
  const std::filesystem::path file = capture_folder / "truth/keypoints.json";
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const nlohmann::json& frames = fields.Array(fields.Member(root, "", "frames"), "frames");
  std::vector<std::vector<int>> visible(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string at = Field("frames", i);
    const nlohmann::json& objects = fields.Array(fields.Member(frames[i], at, "objects"), Field(at, "objects"));
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const std::string object_at = Field(Field(at, "objects"), k);
      visible[i].push_back(
          fields.Integer(fields.Member(objects[k], object_at, "visible_pixels"), Field(object_at, "visible_pixels")));
    }
  }
  return visible;
}

GroundTruth ReadGroundTruth(const std::filesystem::path& file, std::size_t expected_frames) {
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const std::string format = fields.String(fields.Member(root, "", "format"), "format");
  if (format != kGroundTruthFormat) {
    fields.Fail("format", "expected \"" + std::string(kGroundTruthFormat) + "\", got \"" + format + "\"");
  }
  GroundTruth truth;
  const nlohmann::json& frames = fields.Array(fields.Member(root, "", "frames"), "frames");
  if (expected_frames > 0 && frames.size() != expected_frames) {
    fields.Fail("frames", "has " + std::to_string(frames.size()) + " frames but scene.json has " +
                              std::to_string(expected_frames));
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string at = Field("frames", i);
    truth.world_from_camera.push_back(
        fields.Rigid(fields.Member(frames[i], at, "world_from_camera"), Field(at, "world_from_camera")));
  }
  if (const nlohmann::json* objects = fields.OptionalMember(root, "", "objects")) {
    fields.Array(*objects, "objects");
    for (std::size_t j = 0; j < objects->size(); ++j) {
      const std::string at = Field("objects", j);
      const nlohmann::json& value = (*objects)[j];
      GroundTruthObject object;
      object.name = fields.String(fields.Member(value, at, "name"), Field(at, "name"));
      object.world_from_object =
          fields.Rigid(fields.Member(value, at, "world_from_object"), Field(at, "world_from_object"));
      if (const nlohmann::json* id = fields.OptionalMember(value, at, "instance_id")) {
        object.instance_id = fields.Integer(*id, Field(at, "instance_id"));
      }
      truth.objects.push_back(std::move(object));
    }
  }
  if (const nlohmann::json* primitives = fields.OptionalMember(root, "", "primitives")) {
    fields.Array(*primitives, "primitives");
    for (std::size_t j = 0; j < primitives->size(); ++j) {
      const std::string at = Field("primitives", j);
      const nlohmann::json& value = (*primitives)[j];
      GroundTruthPrimitive primitive;
      primitive.shape = fields.ReadPrimitive(value, at);
      if (const nlohmann::json* id = fields.OptionalMember(value, at, "instance_id")) {
        primitive.instance_id = fields.Integer(*id, Field(at, "instance_id"));
      }
      if (const nlohmann::json* kind = fields.OptionalMember(value, at, "kind")) {
        primitive.kind = fields.String(*kind, Field(at, "kind"));
      }
      if (const nlohmann::json* mesh = fields.OptionalMember(value, at, "mesh")) {
        primitive.mesh = fields.String(*mesh, Field(at, "mesh"));
      }
      truth.primitives.push_back(std::move(primitive));
    }
  }
  if (const nlohmann::json* surface = fields.OptionalMember(root, "", "surface")) {
    truth.surface = fields.String(*surface, "surface");
  }
  if (const nlohmann::json* hand_eye = fields.OptionalMember(root, "", "hand_eye_error")) {
    truth.true_camera_from_kinematic_camera =
        fields.Rigid(fields.Member(*hand_eye, "hand_eye_error", "true_camera_from_kinematic_camera"),
                     "hand_eye_error.true_camera_from_kinematic_camera");
  }
  return truth;
}

void WriteGroundTruth(const GroundTruth& truth, const std::filesystem::path& file) {
  nlohmann::json root;
  root["format"] = kGroundTruthFormat;
  root["frames"] = nlohmann::json::array();
  for (const Rigid3d& pose : truth.world_from_camera) {
    root["frames"].push_back({{"world_from_camera", RigidToJson(pose)}});
  }
  root["objects"] = nlohmann::json::array();
  for (const GroundTruthObject& object : truth.objects) {
    root["objects"].push_back({{"name", object.name},
                               {"world_from_object", RigidToJson(object.world_from_object)},
                               {"instance_id", object.instance_id}});
  }
  root["primitives"] = nlohmann::json::array();
  for (const GroundTruthPrimitive& primitive : truth.primitives) {
    nlohmann::json json = PrimitiveToJson(primitive.shape);
    json["instance_id"] = primitive.instance_id;
    if (primitive.kind != "primitive") json["kind"] = primitive.kind;
    if (!primitive.mesh.empty()) json["mesh"] = primitive.mesh;
    root["primitives"].push_back(std::move(json));
  }
  if (!truth.surface.empty()) root["surface"] = truth.surface;
  if (truth.true_camera_from_kinematic_camera) {
    root["hand_eye_error"] = {
        {"true_camera_from_kinematic_camera", RigidToJson(*truth.true_camera_from_kinematic_camera)}};
  }
  WriteJsonAtomically(file, root);
}

std::vector<Primitive> KnownObjectSolids(const Capture& capture, const GroundTruth& truth) {
  std::vector<Primitive> solids;
  for (const GroundTruthObject& object : truth.objects) {
    const auto known = std::find_if(capture.objects.begin(), capture.objects.end(),
                                    [&](const KnownObject& k) { return k.name == object.name; });
    if (known == capture.objects.end()) {
      throw std::runtime_error((capture.folder / "groundtruth.json").string() + ": objects: '" + object.name +
                               "' is not an object of scene.json");
    }
    // The object's cuboid as scene.json gives it, as Level 3's predictions use it
    // (objects/object_model.h), else the mesh's bounding box.
    Eigen::AlignedBox3d box;
    if (known->cuboid) {
      box = *known->cuboid;
    } else {
      TriangleMesh mesh = ReadMesh(capture.folder / known->mesh);
      mesh.Scale(known->mesh_scale);
      box = mesh.BoundingBox();
    }
    solids.push_back(Primitive::Cuboid(object.world_from_object * Rigid3d({1, 0, 0, 0}, box.center()),
                                       box.sizes().cwiseMax(1e-4)));
  }
  return solids;
}

}  // namespace mvf
