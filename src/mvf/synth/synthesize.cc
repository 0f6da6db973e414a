#include "mvf/synth/synthesize.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/geometry/cuboid_keypoints.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/image_io.h"
#include "mvf/io/json_fields.h"
#include "mvf/io/mesh_io.h"
#include "mvf/render/renderer.h"
#include "mvf/synth/known_objects.h"
#include "mvf/synth/texture.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/timer.h"

namespace mvf {

nlohmann::json SynthOptionsToJson(const SynthOptions& options) { return options; }

SynthOptions SynthOptionsFromJson(const nlohmann::json& json, const std::string& context) {
  SynthOptions reference;
  reference.models.emplace_back();
  return OptionsFromJson<SynthOptions>(json, SynthOptionsToJson(reference), context);
}

MVF_DEFINE_OPTIONS_JSON(ExternalModelOptions, path, scale, name, symmetry)

MVF_DEFINE_OPTIONS_JSON(SensorOptions, noise_sigma, blur_sigma_px)

bool SensorOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("noise_sigma", noise_sigma, 0.0, 0.2)
      .InRange("blur_sigma_px", blur_sigma_px, 0.0, 3.0);
}

MVF_DEFINE_OPTIONS_JSON(SynthOptions, seed, num_frames, width, height, min_fx, max_fx, distortion, num_known_boxes, num_known_cans, num_known_bottles, num_known_plain_boxes, num_known_pairs, near_size_decoy, models, layout, path, noise, state_pose_accuracy, sensor, rig, shadows, supersampling, surface_spacing)

bool SynthOptions::Check(std::string* why) const {
  OptionChecks checks(why);
  checks.InRange("num_frames", num_frames, 1, 2000)
      .InRange("width", width, 64, 4096)
      .InRange("height", height, 64, 4096)
      .Greater("min_fx", min_fx, 0)
      .AtLeast("max_fx", max_fx, min_fx)
      .InRange("num_known_boxes", num_known_boxes, 0, 10)
      .InRange("num_known_cans", num_known_cans, 0, 10)
      .InRange("num_known_bottles", num_known_bottles, 0, 10)
      .InRange("num_known_plain_boxes", num_known_plain_boxes, 0, 10)
      .InRange("num_known_pairs", num_known_pairs, 0, 10);
  for (std::size_t k = 0; k < distortion.size(); ++k) {
    checks.InRange("distortion[" + std::to_string(k) + "]", distortion[k], -1.0, 1.0);
  }
  for (std::size_t m = 0; m < models.size(); ++m) {
    const std::string key = "models[" + std::to_string(m) + "]";
    checks.That(!models[m].path.empty(), key + ".path", models[m].path, "must name a mesh file")
        .Greater(key + ".scale", models[m].scale, 0)
        .That(models[m].symmetry == "none" || models[m].symmetry == "cylindrical", key + ".symmetry",
              models[m].symmetry, "must be \"none\" or \"cylindrical\"");
  }
  return checks.Part("layout", layout)
      .Part("path", path)
      .Part("noise", noise)
      .Part("sensor", sensor)
      .Part("rig", rig)
      .InRange("supersampling", supersampling, 1, 4)
      .InRange("surface_spacing", surface_spacing, 0.0005, 0.02);
}

std::string SynthResult::BriefReport() const {
  std::ostringstream text;
  text.precision(3);
  text << num_frames << " frames, " << num_primitives << " unknown and " << num_known
       << " known objects";
  if (num_left_out > 0) text << " (" << num_left_out << " left out: no free spot)";
  text << "; layout " << layout_s << " s, render " << render_s << " s, write " << write_s
       << " s, total " << total_s << " s";
  return text.str();
}

namespace {

// Class mask values (docs/formats.md): PS-CNN ids for primitives, then table and known objects.
constexpr std::uint8_t kClassCuboid = 2;
constexpr std::uint8_t kClassCylinder = 3;
constexpr std::uint8_t kClassTable = 100;
constexpr std::uint8_t kClassKnown = 200;

// Streams of the master seed, one per independent random choice.
enum Stream : std::uint64_t {
  kModelsStream = 1, kLayoutStream, kTextureStream, kPathStream, kNoiseStream, kCameraStream,
  kLightStream, kSurfaceStream, kRigStream, kFrameStreamBase = 1000
};

// Texture coordinates by projecting each triangle onto the plane of its dominant normal axis,
// one texture tile per `tile` metres (the renderer wraps).
void SetPlanarUvs(TriangleMesh& mesh, double tile) {
  mesh.triangle_uvs.clear();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3f& p = mesh.vertices[t[c]];
      mesh.triangle_uvs.emplace_back(static_cast<float>(p[a] / tile), static_cast<float>(p[b] / tile));
    }
  }
}

TriangleMesh TexturedSlab(const Eigen::Vector3d& size, const Eigen::Vector3d& centre, cv::Mat texture, double tile) {
  TriangleMesh mesh = MakeBoxMesh(size);
  mesh.Transform(Rigid3d(Eigen::Quaterniond::Identity(), centre));
  SetPlanarUvs(mesh, tile);
  mesh.materials[0].texture = std::move(texture);
  return mesh;
}

// A real shape's true surface in the capture (groundtruth.json's primitives[k].mesh).
std::string TrueShapePath(int instance_id) {
  char name[48];
  std::snprintf(name, sizeof name, "truth/shapes/%03d.ply", instance_id);
  return name;
}

std::string FrameName(std::size_t i) {
  char name[16];
  std::snprintf(name, sizeof(name), "%06zu.png", i);
  return name;
}

// Optical blur, then sensor noise, then 8-bit quantisation. `seed` makes the noise
// reproducible per frame.
cv::Mat SimulateSensor(const cv::Mat& color, const SensorOptions& options, std::uint64_t seed) {
  cv::Mat image = color.clone();
  if (options.blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), options.blur_sigma_px);
  if (options.noise_sigma > 0) {
    cv::Mat noise(image.size(), image.type());
    cv::RNG(seed).fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(options.noise_sigma));
    image += noise;
  }
  cv::Mat out;
  image.convertTo(out, CV_8UC3, 255.0);
  return out;
}

Camera RandomCamera(const SynthOptions& options, Rng& rng) {
  Camera camera;
  camera.width = options.width;
  camera.height = options.height;
  const double scale = options.width / 640.0;
  camera.fx = rng.Uniform(options.min_fx, options.max_fx) * scale;
  camera.fy = camera.fx * (1 + rng.Uniform(-0.002, 0.002));
  camera.cx = (options.width - 1) / 2.0 + rng.Uniform(-4, 4) * scale;
  camera.cy = (options.height - 1) / 2.0 + rng.Uniform(-4, 4) * scale;
  camera.distortion = options.distortion;
  return camera;
}

std::vector<KnownModel> MakeKnownModels(const SynthOptions& options, Rng& rng) {
  std::vector<KnownModel> models;
  for (int i = 0; i < options.num_known_boxes; ++i) models.push_back(MakeGroceryBox("GroceryBox" + std::to_string(i), rng));
  for (int i = 0; i < options.num_known_cans; ++i) models.push_back(MakeCan("Can" + std::to_string(i), rng));
  for (int i = 0; i < options.num_known_bottles; ++i) models.push_back(MakeBottle("Bottle" + std::to_string(i), rng));
  for (int i = 0; i < options.num_known_plain_boxes; ++i) models.push_back(MakePlainBox("PlainBox" + std::to_string(i), rng));
  for (const ExternalModelOptions& external : options.models) {
    const std::filesystem::path path(external.path);
    const std::string name = external.name.empty() ? path.stem().string() : external.name;
    models.push_back(LoadKnownModel(path, external.scale, name,
                                    external.symmetry == "cylindrical" ? Symmetry::kCylindrical : Symmetry::kNone));
  }
  for (int i = 0; i < std::min<int>(options.num_known_pairs, models.size()); ++i) models[i].copies = 2;
  if (options.near_size_decoy) {
    const int box = options.num_known_plain_boxes > 0 ? options.num_known_boxes + options.num_known_cans + options.num_known_bottles
                    : options.num_known_boxes > 0     ? 0
                                                      : -1;
    if (box >= 0) models.push_back(MakeNearSizeTwin(models[box], rng));
  }
  for (std::size_t i = 0; i < models.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (models[i].name == models[j].name) {
        throw std::invalid_argument("two known objects are named \"" + models[i].name + "\"");
      }
    }
  }
  return models;
}

// Copies the files of a user mesh's folder (mesh, material, textures) into `folder`.
void CopyModelFolder(const std::filesystem::path& source, const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  for (const auto& entry : std::filesystem::directory_iterator(source.parent_path().empty() ? "." : source.parent_path())) {
    if (entry.is_regular_file()) {
      std::filesystem::copy_file(entry.path(), folder / entry.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }
}

// Dense samples of the visible true surfaces: the table top outside the objects' footprints and
// every object surface except faces resting on the table.
PointCloud SampleTrueSurfaces(const TabletopLayout& layout, const std::vector<TriangleMesh>& object_meshes,
                              double spacing, Rng& rng) {
  PointCloud cloud;
  TriangleMesh top;
  const float hx = static_cast<float>(0.5 * layout.table_size.x()), hy = static_cast<float>(0.5 * layout.table_size.y());
  const float z = static_cast<float>(layout.table_height);
  top.vertices = {{-hx, -hy, z}, {hx, -hy, z}, {hx, hy, z}, {-hx, hy, z}};
  top.triangles = {{0, 1, 2}, {0, 2, 3}};
  const SurfaceSamples table = SampleSurface(top, spacing, rng);
  std::vector<std::vector<cv::Point2f>> footprints;
  for (const PlacedObject& object : layout.objects) {
    std::vector<cv::Point2f> polygon;
    for (const Eigen::Vector2d& p : object.footprint) polygon.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    footprints.push_back(std::move(polygon));
  }
  for (std::size_t i = 0; i < table.points.size(); ++i) {
    const cv::Point2f xy(table.points[i].x(), table.points[i].y());
    bool covered = false;
    for (const auto& polygon : footprints) covered |= cv::pointPolygonTest(polygon, xy, false) > 0;
    if (!covered) {
      cloud.points.push_back(table.points[i]);
      cloud.normals.push_back(table.normals[i]);
    }
  }
  for (const TriangleMesh& mesh : object_meshes) {
    const SurfaceSamples samples = SampleSurface(mesh, spacing, rng);
    for (std::size_t i = 0; i < samples.points.size(); ++i) {
      const bool resting = samples.points[i].z() < z + 5e-4f && samples.normals[i].z() < -0.9f;
      if (resting) continue;
      cloud.points.push_back(samples.points[i]);
      cloud.normals.push_back(samples.normals[i]);
    }
  }
  return cloud;
}

// The floor, four walls (not shadow casters, so the room does not shade the table), the table
// top and its legs.
void AddRoomAndTable(const TabletopLayout& layout, Rng& texture_rng, RenderScene& scene) {
  const double h = layout.table_height;
  scene.AddMesh(TexturedSlab({12, 12, 0.02}, {0, 0, -0.01}, MakeFloorTexture(512, texture_rng), 1.0), {0, 0, true});
  const Eigen::Vector2d room = layout.room_half_size;
  const cv::Mat wall_texture = MakeWallTexture(1024, texture_rng);
  for (int side = 0; side < 4; ++side) {
    const bool along_x = side < 2;
    const double sign = side % 2 == 0 ? 1 : -1;
    const Eigen::Vector3d size = along_x ? Eigen::Vector3d(2 * room.x(), 0.05, 2.6) : Eigen::Vector3d(0.05, 2 * room.y(), 2.6);
    const Eigen::Vector3d centre = along_x ? Eigen::Vector3d(0, sign * room.y(), 1.3) : Eigen::Vector3d(sign * room.x(), 0, 1.3);
    scene.AddMesh(TexturedSlab(size, centre, wall_texture, 2.6), {0, 0, false});
  }
  const cv::Mat top_texture = texture_rng.Bernoulli(0.7) ? MakeWoodTexture(1024, texture_rng) : MakeClothTexture(1024, texture_rng);
  constexpr double kTopThickness = 0.03;
  scene.AddMesh(TexturedSlab({layout.table_size.x(), layout.table_size.y(), kTopThickness}, {0, 0, h - kTopThickness / 2},
                             top_texture, 0.7),
                {0, kClassTable, true});
  const cv::Mat leg_texture = MakeWoodTexture(256, texture_rng);
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d centre((leg & 1 ? 0.5 : -0.5) * layout.table_size.x() * 0.9,
                                 (leg & 2 ? 0.5 : -0.5) * layout.table_size.y() * 0.9, (h - kTopThickness) / 2);
    scene.AddMesh(TexturedSlab({0.05, 0.05, h - kTopThickness}, centre, leg_texture, 0.5), {0, 0, true});
  }
  for (const Cabinet& cabinet : layout.cabinets) {
    scene.AddMesh(TexturedSlab(cabinet.size, cabinet.centre, MakeCabinetTexture(512, texture_rng), 1.0), {0, 0, false});
  }
}

// Removes `path` (a folder) if it exists; errors are reported, not thrown, since the new capture
// is already in place by then.
void RemoveQuietly(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::remove_all(path, error);
  if (error) spdlog::warn("synth: could not remove {}: {}", path.string(), error.message());
}

}  // namespace

SynthOptions SmallTestCaptureOptions(int num_frames, int num_primitives) {
  SynthOptions options;
  options.num_frames = num_frames;
  options.width = 160;
  options.height = 120;
  options.supersampling = 1;
  options.layout.num_primitives = num_primitives;
  return options;
}

SynthResult Synthesize(const SynthOptions& options, const std::filesystem::path& out, bool overwrite,
                       const ProgressCallback& progress) {
  THROW_CHECK_OPTIONS(options);
  if (std::filesystem::exists(out) && !overwrite) {
    throw std::runtime_error(out.string() + ": already exists (pass --overwrite to replace it)");
  }
  const Timer total_timer;
  SynthResult result;
  const std::uint64_t seed = options.seed;

  // --- Layout and scene content.
  Timer timer;
  Rng model_rng(Rng::DeriveSeed(seed, kModelsStream));
  const std::vector<KnownModel> models = MakeKnownModels(options, model_rng);
  // One mesh per instance to place; a second copy goes beside the first.
  std::vector<const TriangleMesh*> model_meshes;
  std::vector<int> model_of_mesh, beside;
  for (std::size_t m = 0; m < models.size(); ++m) {
    for (int copy = 0; copy < models[m].copies; ++copy) {
      beside.push_back(copy == 0 ? -1 : static_cast<int>(model_meshes.size()) - 1);
      model_meshes.push_back(&models[m].mesh);
      model_of_mesh.push_back(static_cast<int>(m));
    }
  }
  Rng layout_rng(Rng::DeriveSeed(seed, kLayoutStream));
  const TabletopLayout layout = GenerateLayout(options.layout, model_meshes, layout_rng, beside);

  Rng texture_rng(Rng::DeriveSeed(seed, kTextureStream));
  RenderScene scene;
  AddRoomAndTable(layout, texture_rng, scene);

  GroundTruth truth;
  std::vector<TriangleMesh> object_meshes;  // world frame, for the surface samples
  std::vector<std::pair<std::string, std::size_t>> true_shapes;  // a real shape's path and its object_meshes index
  std::vector<bool> model_placed(models.size(), false);
  int next_instance = 1;
  // Known objects first (instance ids 1..K), then primitives.
  for (int pass = 0; pass < 2; ++pass) {
    for (const PlacedObject& object : layout.objects) {
      const bool known = object.known_index >= 0;
      if (known != (pass == 0)) continue;
      TriangleMesh mesh;
      RenderLabels labels;
      labels.instance_id = static_cast<std::uint16_t>(next_instance);
      if (known) {
        const int m = model_of_mesh[object.known_index];
        mesh = models[m].mesh;
        mesh.Transform(object.world_from_object);
        labels.class_id = kClassKnown;
        truth.objects.push_back({models[m].name, object.world_from_object, next_instance});
        model_placed[m] = true;
        ++result.num_known;
      } else {
        // Fine tessellation: a 512-gon is within 1.2 um of the true cylinder, so the rendered
        // depth stays within 1 mm of the analytic one even for grazing silhouette rays.
        if (object.mesh) {
          mesh = *object.mesh;
          mesh.Transform(object.world_from_object);
        } else {
          mesh = object.primitive->ToMesh(512);
        }
        mesh.materials[0].texture = MakeObjectTexture(512, texture_rng);
        labels.class_id = object.primitive->type == Primitive::Type::kCuboid ? kClassCuboid : kClassCylinder;
        truth.primitives.push_back({*object.primitive, next_instance, std::string(EnumName(object.shape)),
                                    object.mesh ? TrueShapePath(next_instance) : std::string()});
        if (object.mesh) true_shapes.push_back({truth.primitives.back().mesh, object_meshes.size()});
        ++result.num_primitives;
      }
      ++next_instance;
      object_meshes.push_back(mesh);
      scene.AddMesh(std::move(mesh), labels);
    }
  }
  result.num_left_out = options.layout.num_primitives + static_cast<int>(model_meshes.size()) -
                        result.num_primitives - result.num_known;
  scene.Commit();

  // --- Cameras and light.
  Rng path_rng(Rng::DeriveSeed(seed, kPathStream));
  truth.world_from_camera = GenerateCameraPath(options.path, options.num_frames, layout.ObjectsCentre(),
                                                0.5 * layout.table_size, path_rng);
  Rng noise_rng(Rng::DeriveSeed(seed, kNoiseStream));
  const NoisyPoses noisy = ApplyKinematicNoise(truth.world_from_camera, options.noise, noise_rng);
  truth.true_camera_from_kinematic_camera = noisy.true_camera_from_kinematic_camera;
  Rng camera_rng(Rng::DeriveSeed(seed, kCameraStream));
  const Camera camera = RandomCamera(options, camera_rng);
  Rng light_rng(Rng::DeriveSeed(seed, kLightStream));
  RenderOptions render_options;
  const double light_elevation = light_rng.Uniform(35, 80) * M_PI / 180, light_azimuth = light_rng.Uniform(-M_PI, M_PI);
  render_options.direction_to_light =
      Eigen::Vector3d(std::cos(light_elevation) * std::cos(light_azimuth),
                      std::cos(light_elevation) * std::sin(light_azimuth), std::sin(light_elevation));
  render_options.light_intensity = light_rng.Uniform(0.55, 0.85);
  render_options.ambient = light_rng.Uniform(0.25, 0.4);
  render_options.shadows = options.shadows;
  render_options.supersampling = options.supersampling;
  Rng rig_rng(Rng::DeriveSeed(seed, kRigStream));
  const RigOverlay rig(options.rig, cv::Size(options.width, options.height), options.num_frames, rig_rng);
  result.layout_s = timer.ElapsedSeconds();

  // --- Render and write the frames into a folder beside `out`.
  std::filesystem::path staging = out;
  staging.replace_filename("." + out.filename().string() + ".partial" + std::to_string(getpid()));
  RemoveQuietly(staging);
  std::filesystem::create_directories(staging);
  try {
    timer.Restart();
    std::vector<nlohmann::json> keypoints(options.num_frames);
    std::vector<std::array<Eigen::Vector3d, kNumCuboidKeypoints>> object_keypoints;  // per placed known object
    for (const GroundTruthObject& object : truth.objects) {
      const auto model = std::find_if(models.begin(), models.end(),
                                      [&](const KnownModel& m) { return m.name == object.name; });
      object_keypoints.push_back(CuboidKeypoints(model->mesh.BoundingBox()));
    }
    std::mutex progress_mutex;
    std::size_t done = 0;
    tbb::parallel_for(0, options.num_frames, [&](int i) {
      const Rigid3d& world_from_camera = truth.world_from_camera[i];
      RenderedView view = RenderView(scene, camera, world_from_camera, render_options);
      // What the rig puts in view, rigid to the camera; the room is the backdrop's background.
      if (rig.Any()) rig.Apply(i, view.class_id == 0, &view.color, &view.depth, &view.instance);
      const std::string name = FrameName(i);
      WriteImage(staging / "images" / name,
                 SimulateSensor(view.color, options.sensor, Rng::DeriveSeed(seed, kFrameStreamBase + i)));
      WriteImage(TrueDepthPath(staging, i), DepthToMillimetres(view.depth));
      WriteImage(staging / "truth/instance" / name, view.instance);
      WriteImage(staging / "truth/class" / name, view.class_id);
      // True DOPE keypoints of every placed known object.
      nlohmann::json frame = {{"image", "images/" + name}, {"objects", nlohmann::json::array()}};
      const Rigid3d camera_from_world = world_from_camera.Inverse();
      for (std::size_t k = 0; k < truth.objects.size(); ++k) {
        const GroundTruthObject& object = truth.objects[k];
        nlohmann::json projected = nlohmann::json::array(), in_image = nlohmann::json::array();
        for (const Eigen::Vector3d& p : object_keypoints[k]) {
          const Eigen::Vector3d p_in_camera = camera_from_world * (object.world_from_object * p);
          const bool in_front = p_in_camera.z() > 1e-6;
          const Eigen::Vector2d pixel = in_front ? camera.Project(p_in_camera) : Eigen::Vector2d(-1, -1);
          projected.push_back({pixel.x(), pixel.y()});
          in_image.push_back(in_front && camera.InImage(pixel));
        }
        frame["objects"].push_back({{"name", object.name},
                                    {"instance_id", object.instance_id},
                                    {"projected_cuboid", projected},
                                    {"in_image", in_image},
                                    {"visible_pixels", cv::countNonZero(view.instance == object.instance_id)}});
      }
      keypoints[i] = std::move(frame);
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress) progress("render", done, options.num_frames);
    });
    if (!rig.RigMask().empty()) WriteImage(staging / "truth/rig_mask.png", rig.RigMask());
    result.render_s = timer.ElapsedSeconds();

    timer.Restart();
    Capture capture;
    capture.folder = staging;
    capture.camera = camera;
    for (int i = 0; i < options.num_frames; ++i) {
      capture.frames.push_back({"images/" + FrameName(i), noisy.kinematic_world_from_camera[i], camera, false, std::nullopt});
    }
    if (options.state_pose_accuracy && options.noise.rotation_sigma_deg > 0 && options.noise.translation_sigma_m > 0) {
      capture.pose_accuracy = PoseAccuracy{options.noise.rotation_sigma_deg, options.noise.translation_sigma_m};
    }
    for (std::size_t m = 0; m < models.size(); ++m) {
      if (!model_placed[m] && models[m].copies > 0) continue;  // found no free spot
      const KnownModel& model = models[m];
      const std::filesystem::path folder = std::filesystem::path("models") / model.name;
      KnownObject object;
      object.name = model.name;
      object.symmetry = model.symmetry;
      if (model.source.empty()) {
        WriteObj(staging / folder / (model.name + ".obj"), model.mesh);
        object.mesh = (folder / (model.name + ".obj")).generic_string();
      } else {
        CopyModelFolder(model.source, staging / folder);
        object.mesh = (folder / model.source.filename()).generic_string();
        object.mesh_scale = model.source_scale;
      }
      capture.objects.push_back(std::move(object));
    }
    WriteCapture(capture);
    Rng surface_rng(Rng::DeriveSeed(seed, kSurfaceStream));
    WritePointCloudPly(staging / "groundtruth_surface.ply",
                       SampleTrueSurfaces(layout, object_meshes, options.surface_spacing, surface_rng));
    truth.surface = "groundtruth_surface.ply";
    for (const auto& [path, index] : true_shapes) WriteMeshPly(staging / path, object_meshes[index], {});
    WriteGroundTruth(truth, staging / "groundtruth.json");
    WriteJsonAtomically(staging / "truth/keypoints.json",
                        {{"format", "mvfusion-keypoints/1"}, {"frames", keypoints}});
    WriteJsonAtomically(staging / "truth/synth_options.json", SynthOptionsToJson(options));
    result.write_s = timer.ElapsedSeconds();

    // Swap the finished capture into place.
    if (std::filesystem::exists(out)) {
      std::filesystem::path old = out;
      old.replace_filename("." + out.filename().string() + ".old" + std::to_string(getpid()));
      std::filesystem::rename(out, old);
      std::filesystem::rename(staging, out);
      RemoveQuietly(old);
    } else {
      std::filesystem::rename(staging, out);
    }
  } catch (...) {
    RemoveQuietly(staging);
    throw;
  }
  result.num_frames = options.num_frames;
  result.total_s = total_timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
