#include "mvf/io/scene_model.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "mvf/io/atomic_file.h"
#include "mvf/io/json_fields.h"

namespace mvf {

namespace {

void ReadScoreAndViews(const JsonFields& fields, const nlohmann::json& value, const std::string& at,
                       double* score, int* views) {
  if (const nlohmann::json* s = fields.OptionalMember(value, at, "score")) {
    *score = fields.Number(*s, Field(at, "score"));
  }
  if (const nlohmann::json* v = fields.OptionalMember(value, at, "views")) {
    *views = fields.Integer(*v, Field(at, "views"));
  }
}

}  // namespace

std::string PrimitiveName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "primitive_%03zu", index);
  return name;
}

std::vector<std::string> ObjectInstanceNames(const SceneModel& model) {
  std::vector<std::string> names;
  std::map<std::string, int> instances;
  for (const SceneObject& object : model.objects) {
    // MoveIt's scene text reads a name to the end of its line; spaces would survive but confuse tools.
    std::string name = object.name.empty() ? "object" : object.name;
    std::replace_if(name.begin(), name.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }, '_');
    const int instance = ++instances[name];
    names.push_back(instance > 1 ? name + "_" + std::to_string(instance) : name);
  }
  return names;
}

SceneModel ReadSceneModel(const std::filesystem::path& file, std::size_t expected_frames) {
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const std::string format = fields.String(fields.Member(root, "", "format"), "format");
  if (format != kSceneModelFormat) {
    fields.Fail("format", "expected \"" + std::string(kSceneModelFormat) + "\", got \"" + format + "\"");
  }
  SceneModel model;
  const nlohmann::json& frames = fields.Array(fields.Member(root, "", "frames"), "frames");
  if (expected_frames > 0 && frames.size() != expected_frames) {
    fields.Fail("frames", "has " + std::to_string(frames.size()) + " frames but the capture has " +
                              std::to_string(expected_frames));
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string at = Field("frames", i);
    SceneFrame frame;
    frame.image = fields.String(fields.Member(frames[i], at, "image"), Field(at, "image"));
    frame.world_from_camera =
        fields.Rigid(fields.Member(frames[i], at, "world_from_camera"), Field(at, "world_from_camera"));
    if (const nlohmann::json* range = fields.OptionalMember(frames[i], at, "depth_range")) {
      const std::string range_at = Field(at, "depth_range");
      fields.Array(*range, range_at, 2);
      frame.depth_range = std::pair(fields.Number((*range)[0], Field(range_at, 0)), fields.Number((*range)[1], Field(range_at, 1)));
    }
    if (const nlohmann::json* depth_map = fields.OptionalMember(frames[i], at, "depth_map")) {
      frame.depth_map = fields.String(*depth_map, Field(at, "depth_map"));
    }
    if (const nlohmann::json* registered = fields.OptionalMember(frames[i], at, "registered")) {
      frame.registration.registered = fields.Bool(*registered, Field(at, "registered"));
    }
    if (const nlohmann::json* keyframe = fields.OptionalMember(frames[i], at, "keyframe")) {
      frame.registration.keyframe = fields.Bool(*keyframe, Field(at, "keyframe"));
    }
    if (const nlohmann::json* replaced = fields.OptionalMember(frames[i], at, "prior_replaced")) {
      frame.registration.prior_replaced = fields.Bool(*replaced, Field(at, "prior_replaced"));
    }
    if (const nlohmann::json* note = fields.OptionalMember(frames[i], at, "registration_note")) {
      frame.registration.note = fields.String(*note, Field(at, "registration_note"));
    }
    if (const nlohmann::json* suspect = fields.OptionalMember(frames[i], at, "suspect")) {
      frame.registration.suspect = fields.String(*suspect, Field(at, "suspect"));
    }
    if (const nlohmann::json* correction = fields.OptionalMember(frames[i], at, "correction")) {
      const std::string correction_at = Field(at, "correction");
      frame.registration.correction = FrameRegistration::Correction{
          fields.Number(fields.Member(*correction, correction_at, "rotation_deg"), Field(correction_at, "rotation_deg")),
          fields.Number(fields.Member(*correction, correction_at, "translation_m"), Field(correction_at, "translation_m")),
          fields.Number(fields.Member(*correction, correction_at, "sigmas"), Field(correction_at, "sigmas"))};
    }
    if (const nlohmann::json* placement = fields.OptionalMember(frames[i], at, "placement")) {
      const std::string placement_at = Field(at, "placement");
      frame.registration.placement = PoseAccuracy{
          fields.Number(fields.Member(*placement, placement_at, "rotation_deg"), Field(placement_at, "rotation_deg")),
          fields.Number(fields.Member(*placement, placement_at, "translation_m"), Field(placement_at, "translation_m"))};
    }
    model.frames.push_back(std::move(frame));
  }
  if (const nlohmann::json* cloud = fields.OptionalMember(root, "", "point_cloud")) {
    model.point_cloud = fields.String(*cloud, "point_cloud");
  }
  if (const nlohmann::json* mesh = fields.OptionalMember(root, "", "surface_mesh")) {
    model.surface_mesh = fields.String(*mesh, "surface_mesh");
  }
  if (const nlohmann::json* table = fields.OptionalMember(root, "", "table")) {
    const nlohmann::json& plane = fields.Array(fields.Member(*table, "table", "plane"), "table.plane", 4);
    Eigen::Vector4d coefficients;
    for (int k = 0; k < 4; ++k) coefficients[k] = fields.Number(plane[k], Field("table.plane", k));
    model.table_plane = coefficients;
  }
  for (const char* key : {"primitives", "explained_primitives"}) {
    const nlohmann::json* primitives = fields.OptionalMember(root, "", key);
    if (!primitives) continue;
    fields.Array(*primitives, key);
    std::vector<ScenePrimitive>& list = std::string_view(key) == "primitives" ? model.primitives : model.explained_primitives;
    for (std::size_t j = 0; j < primitives->size(); ++j) {
      const std::string at = Field(key, j);
      ScenePrimitive primitive;
      primitive.shape = fields.ReadPrimitive((*primitives)[j], at);
      ReadScoreAndViews(fields, (*primitives)[j], at, &primitive.score, &primitive.views);
      if (const nlohmann::json* points = fields.OptionalMember((*primitives)[j], at, "points")) {
        primitive.points = fields.String(*points, Field(at, "points"));
      }
      list.push_back(std::move(primitive));
    }
  }
  if (const nlohmann::json* objects = fields.OptionalMember(root, "", "objects")) {
    fields.Array(*objects, "objects");
    for (std::size_t j = 0; j < objects->size(); ++j) {
      const std::string at = Field("objects", j);
      const nlohmann::json& value = (*objects)[j];
      SceneObject object;
      object.name = fields.String(fields.Member(value, at, "name"), Field(at, "name"));
      object.world_from_object =
          fields.Rigid(fields.Member(value, at, "world_from_object"), Field(at, "world_from_object"));
      ReadScoreAndViews(fields, value, at, &object.score, &object.views);
      if (const nlohmann::json* d = fields.OptionalMember(value, at, "detector")) {
        object.detector = fields.String(*d, Field(at, "detector"));
        if (object.detector != "keypoints" && object.detector != "shape") {
          fields.Fail(Field(at, "detector"), "\"" + object.detector + "\" is neither \"keypoints\" nor \"shape\"");
        }
      }
      model.objects.push_back(std::move(object));
    }
  }
  if (const nlohmann::json* mask = fields.OptionalMember(root, "", "camera_mask")) {
    model.camera_mask = fields.String(*mask, "camera_mask");
  }
  if (const nlohmann::json* sparse = fields.OptionalMember(root, "", "sparse_points")) {
    model.sparse_points = fields.String(*sparse, "sparse_points");
  }
  if (const nlohmann::json* grasps = fields.OptionalMember(root, "", "grasps")) {
    model.grasps = fields.String(*grasps, "grasps");
  }
  if (const nlohmann::json* labelled = fields.OptionalMember(root, "", "labelled_cloud")) {
    model.labelled_cloud = fields.String(*labelled, "labelled_cloud");
  }
  if (const nlohmann::json* hand_eye = fields.OptionalMember(root, "", "hand_eye")) {
    model.kinematic_camera_from_camera =
        fields.Rigid(fields.Member(*hand_eye, "hand_eye", "kinematic_camera_from_camera"),
                     "hand_eye.kinematic_camera_from_camera");
  }
  if (const nlohmann::json* accuracy = fields.OptionalMember(root, "", "pose_accuracy")) {
    const auto read = [&](const nlohmann::json& value, const std::string& at) {
      return PoseAccuracy{fields.PositiveNumber(fields.Member(value, at, "rotation_deg"), Field(at, "rotation_deg")),
                          fields.PositiveNumber(fields.Member(value, at, "translation_m"), Field(at, "translation_m"))};
    };
    ScenePoseAccuracy pose_accuracy;
    pose_accuracy.used = read(*accuracy, "pose_accuracy");
    pose_accuracy.source = fields.String(fields.Member(*accuracy, "pose_accuracy", "source"), "pose_accuracy.source");
    if (pose_accuracy.source != "capture" && pose_accuracy.source != "estimated") {
      fields.Fail("pose_accuracy.source", "expected \"capture\" or \"estimated\", got \"" + pose_accuracy.source + "\"");
    }
    if (const nlohmann::json* estimated = fields.OptionalMember(*accuracy, "pose_accuracy", "estimated")) {
      pose_accuracy.estimated = read(*estimated, "pose_accuracy.estimated");
    }
    if (const nlohmann::json* placement = fields.OptionalMember(*accuracy, "pose_accuracy", "placement")) {
      const std::string at = "pose_accuracy.placement";
      ScenePlacement read_placement;
      read_placement.median = read(*placement, at);
      read_placement.correlation = fields.Number(fields.Member(*placement, at, "correlation"), Field(at, "correlation"));
      read_placement.independent_frames =
          fields.Number(fields.Member(*placement, at, "independent_frames"), Field(at, "independent_frames"));
      if (const nlohmann::json* hand_eye = fields.OptionalMember(*placement, at, "hand_eye")) {
        read_placement.hand_eye = read(*hand_eye, Field(at, "hand_eye"));
      }
      if (const nlohmann::json* warning = fields.OptionalMember(*placement, at, "warning")) {
        read_placement.warning = fields.String(*warning, Field(at, "warning"));
      }
      pose_accuracy.placement = read_placement;
    }
    model.pose_accuracy = pose_accuracy;
  }
  if (const nlohmann::json* stages = fields.OptionalMember(root, "", "stages")) {
    fields.Array(*stages, "stages");
    for (std::size_t k = 0; k < stages->size(); ++k) model.stages.push_back(fields.String((*stages)[k], Field("stages", k)));
  }
  if (const nlohmann::json* levels = fields.OptionalMember(root, "", "levels")) {
    fields.Array(*levels, "levels");
    for (std::size_t k = 0; k < levels->size(); ++k) {
      model.levels.push_back(fields.Integer((*levels)[k], Field("levels", k)));
    }
  }
  if (const nlohmann::json* timings = fields.OptionalMember(root, "", "timings_s")) {
    if (!timings->is_object()) fields.Fail("timings_s", "expected an object");
    for (const auto& [stage, seconds] : timings->items()) {
      model.timings_s[stage] = fields.Number(seconds, Field("timings_s", stage));
    }
  }
  return model;
}

void WriteSceneModel(const SceneModel& model, const std::filesystem::path& file) {
  nlohmann::json root;
  root["format"] = kSceneModelFormat;
  root["frames"] = nlohmann::json::array();
  for (const SceneFrame& frame : model.frames) {
    nlohmann::json json = {{"image", frame.image}, {"world_from_camera", RigidToJson(frame.world_from_camera)}};
    if (frame.depth_range) json["depth_range"] = {frame.depth_range->first, frame.depth_range->second};
    if (!frame.depth_map.empty()) json["depth_map"] = frame.depth_map;
    json["registered"] = frame.registration.registered;
    if (!frame.registration.keyframe) json["keyframe"] = false;
    if (frame.registration.prior_replaced) json["prior_replaced"] = true;
    if (!frame.registration.note.empty()) json["registration_note"] = frame.registration.note;
    if (!frame.registration.suspect.empty()) json["suspect"] = frame.registration.suspect;
    if (const auto& correction = frame.registration.correction) {
      json["correction"] = {{"rotation_deg", correction->rotation_deg},
                            {"translation_m", correction->translation_m},
                            {"sigmas", correction->sigmas}};
    }
    if (const auto& placement = frame.registration.placement) {
      json["placement"] = {{"rotation_deg", placement->rotation_deg}, {"translation_m", placement->translation_m}};
    }
    root["frames"].push_back(std::move(json));
  }
  if (!model.point_cloud.empty()) root["point_cloud"] = model.point_cloud;
  if (!model.surface_mesh.empty()) root["surface_mesh"] = model.surface_mesh;
  if (model.table_plane) {
    const Eigen::Vector4d& p = *model.table_plane;
    root["table"] = {{"plane", {p[0], p[1], p[2], p[3]}}};
  }
  const auto primitives_json = [](const std::vector<ScenePrimitive>& list) {
    nlohmann::json array = nlohmann::json::array();
    for (const ScenePrimitive& primitive : list) {
      nlohmann::json json = PrimitiveToJson(primitive.shape);
      json["score"] = primitive.score;
      json["views"] = primitive.views;
      if (!primitive.points.empty()) json["points"] = primitive.points;
      array.push_back(std::move(json));
    }
    return array;
  };
  root["primitives"] = primitives_json(model.primitives);
  if (!model.explained_primitives.empty()) root["explained_primitives"] = primitives_json(model.explained_primitives);
  root["objects"] = nlohmann::json::array();
  for (const SceneObject& object : model.objects) {
    root["objects"].push_back({{"name", object.name},
                               {"world_from_object", RigidToJson(object.world_from_object)},
                               {"score", object.score},
                               {"views", object.views},
                               {"detector", object.detector}});
  }
  if (!model.sparse_points.empty()) root["sparse_points"] = model.sparse_points;
  if (!model.camera_mask.empty()) root["camera_mask"] = model.camera_mask;
  if (!model.labelled_cloud.empty()) root["labelled_cloud"] = model.labelled_cloud;
  if (!model.grasps.empty()) root["grasps"] = model.grasps;
  if (model.kinematic_camera_from_camera) {
    root["hand_eye"] = {{"kinematic_camera_from_camera", RigidToJson(*model.kinematic_camera_from_camera)}};
  }
  if (model.pose_accuracy) {
    const auto json = [](const PoseAccuracy& a) {
      return nlohmann::json{{"rotation_deg", a.rotation_deg}, {"translation_m", a.translation_m}};
    };
    nlohmann::json accuracy = json(model.pose_accuracy->used);
    accuracy["source"] = model.pose_accuracy->source;
    if (model.pose_accuracy->estimated) accuracy["estimated"] = json(*model.pose_accuracy->estimated);
    if (const std::optional<ScenePlacement>& placement = model.pose_accuracy->placement) {
      nlohmann::json placed = json(placement->median);
      placed["correlation"] = placement->correlation;
      placed["independent_frames"] = placement->independent_frames;
      if (placement->hand_eye) placed["hand_eye"] = json(*placement->hand_eye);
      if (!placement->warning.empty()) placed["warning"] = placement->warning;
      accuracy["placement"] = std::move(placed);
    }
    root["pose_accuracy"] = std::move(accuracy);
  }
  root["levels"] = model.levels;
  root["stages"] = model.stages;
  root["timings_s"] = model.timings_s;
  WriteJsonAtomically(file, root);
}

}  // namespace mvf
