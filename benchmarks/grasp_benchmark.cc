// Grasp suite: generated 60-frame 640x480 tabletops at sparse and touching clutter (several seeds
// each), the whole of `mvfusion run` (Levels 1-3), then the grasp planner (grasp/grasp_planner.h)
// on the integrated scene model, and its top 5 grasps of every object tried in MuJoCo
// (grasp/grasp_simulation.h) on the scene's truth: the unknown objects as their true solids
// (groundtruth.json), the known objects' meshes at their true poses, all resting on the table.
// Per clutter level, method and kind of object (a Level 2 solid: "unknown"; a Level 3 pose:
// "known"): the planned objects, those with a grasp, top-1 success, success of any of the top 5,
// top-1 collisions before closing, planning and simulation time. The baseline: the planner on the
// true scene (true solids and poses, no cloud), its ceiling without perception's errors. A planned
// object with no true object within 5 cm of its centre (a false solid) counts as failed.
//   build/benchmarks/grasp_benchmark [--seeds 5] [--clutter sparse,touching] [--gripper franka_hand|robotiq_2f85]
//     [--real-shapes] [--cache DIR] [--json out.json] [--details]
// --real-shapes makes every unknown object a real shape, tried in the simulator as its true
// surface (groundtruth.json's primitives[k].mesh; MuJoCo collides with its convex hull, so a
// bottle's neck is the cone from its shoulder to its mouth).
// --cache keeps each scene's capture and run in DIR and reuses them on the next run.

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mvf/grasp/grasp_simulation.h"
#include "mvf/integration/cloud_labels.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/capture.h"
#include "mvf/io/groundtruth.h"
#include "mvf/io/mesh_io.h"
#include "mvf/scene/pipeline.h"
#include "mvf/synth/synthesize.h"
#include "mvf/util/memory.h"
#include "mvf/util/text_table.h"
#include "mvf/util/timer.h"

namespace {

struct Score {
  int objects = 0, grasped = 0, top1 = 0, top5 = 0, collisions = 0;
  double plan_s = 0, simulate_s = 0;
  int scenes = 0;
};

// The truth as the simulator and the baseline planner see it: each body's centre, the table under
// the objects (the generator's world has z up; every object rests on the table).
struct TrueScene {
  mvf::SimulatedScene simulated;
  std::vector<Eigen::Vector3d> centres;  // per body
  std::vector<std::string> kinds;        // per body: groundtruth.json's kind, or the known object's name
  mvf::SceneModel model;                 // the true solids and known objects, for the baseline
};

TrueScene MakeTrueScene(const std::filesystem::path& capture_folder, const mvf::GroundTruth& truth,
                        const std::vector<mvf::ObjectModel>& models) {
  TrueScene scene;
  std::vector<double> lowest;
  for (const mvf::GroundTruthPrimitive& p : truth.primitives) {
    mvf::SimulatedBody body;
    // A real shape as its true surface (world frame), a perfect one as its solid.
    mvf::TriangleMesh mesh;
    if (p.mesh.empty()) {
      body.solid = p.shape;
      mesh = p.shape.ToMesh();
    } else {
      mesh = mvf::ReadMesh(capture_folder / p.mesh);
      body.world_from_mesh = p.shape.world_from_shape;  // the body's frame at its best fit's
      body.mesh = mesh;
      body.mesh.Transform(p.shape.world_from_shape.Inverse());
    }
    scene.simulated.bodies.push_back(body);
    scene.centres.push_back(p.shape.world_from_shape.translation);
    scene.kinds.push_back(p.kind);
    lowest.push_back(std::min_element(mesh.vertices.begin(), mesh.vertices.end(), [](const auto& a, const auto& b) {
                       return a.z() < b.z();
                     })->z());
    scene.model.primitives.push_back({p.shape, 1.0, 1, ""});
  }
  for (const mvf::GroundTruthObject& o : truth.objects) {
    const mvf::ObjectModel* model = mvf::FindObjectModel(models, o.name);
    if (model == nullptr) continue;
    mvf::SimulatedBody body;
    body.mesh = model->mesh;
    body.world_from_mesh = o.world_from_object;
    scene.simulated.bodies.push_back(body);
    scene.centres.push_back(o.world_from_object * model->mesh.BoundingBox().center());
    scene.kinds.push_back(o.name);
    double low = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3f& v : model->mesh.vertices) low = std::min(low, (o.world_from_object * v.cast<double>()).z());
    lowest.push_back(low);
    mvf::SceneObject object;
    object.name = o.name;
    object.world_from_object = o.world_from_object;
    scene.model.objects.push_back(object);
  }
  std::nth_element(lowest.begin(), lowest.begin() + lowest.size() / 2, lowest.end());
  const double table_z = lowest.empty() ? 0 : lowest[lowest.size() / 2];
  scene.simulated.table = Eigen::Vector4d(0, 0, 1, -table_z);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : scene.centres) mean += c / static_cast<double>(scene.centres.size());
  scene.simulated.table_centre = mean;
  scene.model.table_plane = scene.simulated.table;
  return scene;
}

// The true body nearest the planned object's centre within 5 cm, or -1.
int TrueBodyOf(const mvf::ObjectGrasps& object, const mvf::SceneModel& model, const std::vector<mvf::ObjectModel>& models,
               const TrueScene& truth) {
  Eigen::Vector3d centre;
  if (object.kind == "primitive") {
    centre = model.primitives[static_cast<std::size_t>(object.index)].shape.world_from_shape.translation;
  } else {
    const mvf::SceneObject& o = model.objects[static_cast<std::size_t>(object.index)];
    centre = o.world_from_object * mvf::FindObjectModel(models, o.name)->mesh.BoundingBox().center();
  }
  int best = -1;
  double best_distance = 0.05;
  for (std::size_t b = 0; b < truth.centres.size(); ++b) {
    const double d = (truth.centres[b] - centre).norm();
    if (d < best_distance) {
      best_distance = d;
      best = static_cast<int>(b);
    }
  }
  return best;
}

void ScorePlan(const mvf::GraspPlan& plan, const mvf::SceneModel& model, const std::vector<mvf::ObjectModel>& models,
               const TrueScene& truth, const std::string& details, std::map<std::string, Score>* by_kind) {
  for (const mvf::ObjectGrasps& object : plan.objects) {
    Score& score = (*by_kind)[object.kind == "primitive" ? "unknown" : "known"];
    ++score.objects;
    if (object.grasps.empty()) {
      if (!details.empty()) {
        std::fprintf(stderr, "%s: %s no grasp: %d candidates, %d closing, %d free (%d fragile); blocked by table %d, objects %d, cloud %d, itself %d\n",
                     details.c_str(), object.object.c_str(), object.candidates, object.closing, object.collision_free, object.fragile,
                     object.blocked_by_table, object.blocked_by_objects, object.blocked_by_cloud, object.blocked_by_itself);
      }
      continue;
    }
    ++score.grasped;
    const int body = TrueBodyOf(object, model, models, truth);
    if (body < 0) {  // a false object: no grasp of it can hold anything
      if (!details.empty()) std::fprintf(stderr, "%s: %s has no true object within 5 cm\n", details.c_str(), object.object.c_str());
      continue;
    }
    mvf::Timer timer;
    bool any = false;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, object.grasps.size()); ++k) {
      const mvf::GraspOutcome outcome = mvf::SimulateGrasp(truth.simulated, body, object.grasps[k], plan.gripper);
      if (k == 0) {
        score.top1 += outcome == mvf::GraspOutcome::kHeld;
        score.collisions += outcome == mvf::GraspOutcome::kCollision;
        if (!details.empty() && outcome != mvf::GraspOutcome::kHeld) {
          const mvf::Grasp& g = object.grasps[0];
          std::fprintf(stderr, "%s: %s (%s) top-1 %s (score %.2f, robustness %.2f, width %.1f mm, opening %.1f mm, approach z %.2f, centre %.1f mm from the truth)\n",
                       details.c_str(), object.object.c_str(), truth.kinds[static_cast<std::size_t>(body)].c_str(),
                       mvf::EnumName(outcome).c_str(), g.score(), g.robustness,
                       1000 * g.width, 1000 * g.opening, (g.world_from_gripper.rotation * Eigen::Vector3d::UnitZ()).z(),
                       1000 * (truth.centres[static_cast<std::size_t>(body)] - (object.kind == "primitive"
                           ? model.primitives[static_cast<std::size_t>(object.index)].shape.world_from_shape.translation
                           : model.objects[static_cast<std::size_t>(object.index)].world_from_object *
                                 mvf::FindObjectModel(models, model.objects[static_cast<std::size_t>(object.index)].name)->mesh.BoundingBox().center())).norm());
        }
      }
      any |= outcome == mvf::GraspOutcome::kHeld;
    }
    score.top5 += any;
    score.simulate_s += timer.ElapsedSeconds();
  }
}

}  // namespace

int main(int argc, char** argv) {
  mvf::KeepFreedMemory();
  CLI::App app("Grasp benchmark: the planner's grasps tried in MuJoCo on the scenes' truth.");
  int seeds = 5;
  std::vector<std::string> clutters = {"sparse", "touching"};
  std::string json_path = "grasp_benchmark.json", cache;
  app.add_option("--seeds", seeds, "scenes per clutter level (seeds 1..N)");
  app.add_option("--clutter", clutters, "clutter levels")->delimiter(',');
  app.add_option("--cache", cache, "folder that keeps the captures and runs between runs");
  app.add_option("--json", json_path, "where to write the results");
  std::string gripper = "franka_hand";
  app.add_option("--gripper", gripper, "the gripper planned for and simulated: " + mvf::EnumChoices<mvf::GripperPreset>())
      ->check(CLI::IsMember(mvf::EnumNameList<mvf::GripperPreset>()));
  bool details = false, real_shapes = false;
  app.add_flag("--real-shapes", real_shapes,
               "every unknown object a real shape (synth --real-shapes: bottles, tapered cans, rounded and leaning boxes), "
               "simulated as its true surface");
  app.add_flag("--details", details,
               "print each failed top-1 grasp, each planned object with no true object and why each object without a grasp has none, to stderr");
  CLI11_PARSE(app, argc, argv);

  const std::filesystem::path scratch =
      cache.empty() ? std::filesystem::temp_directory_path() / "mvf_grasp_benchmark" : std::filesystem::path(cache);
  mvf::PipelineOptions options;
  options.grasps.gripper = mvf::MakeGripper(mvf::ParseEnum<mvf::GripperPreset>(gripper));
  const std::vector<std::string> methods = {"ours (the run's scene)", "planner on the true scene"};
  std::map<std::string, std::map<std::string, std::map<std::string, Score>>> scores;  // clutter, method, kind
  nlohmann::json json;
  for (const std::string& clutter_name : clutters) {
    const mvf::Clutter clutter = mvf::ParseEnum<mvf::Clutter>(clutter_name);
    for (int seed = 1; seed <= seeds; ++seed) {
      const std::filesystem::path folder = scratch / (clutter_name + (real_shapes ? "_real_" : "_") + std::to_string(seed));
      const std::filesystem::path capture_folder = folder / "capture", out = folder / "out";
      if (!std::filesystem::exists(out / "scene_model.json")) {
        mvf::SynthOptions synth;
        synth.seed = seed;
        synth.layout.clutter = clutter;
        synth.layout.real_shape_fraction = real_shapes ? 1 : 0;
        mvf::Synthesize(synth, capture_folder, /*overwrite=*/true);
        mvf::RunPipeline(capture_folder, out, options);
      }
      const mvf::Capture capture = mvf::ReadCapture(capture_folder, {.check_images = false});
      const mvf::GroundTruth truth = mvf::ReadGroundTruth(capture_folder / "groundtruth.json", capture.frames.size());
      const std::vector<mvf::ObjectModel> models = mvf::LoadObjectModels(capture);
      const TrueScene true_scene = MakeTrueScene(capture_folder, truth, models);
      const mvf::SceneModel model = mvf::ReadSceneModel(out / "scene_model.json", capture.frames.size());
      const mvf::PointCloud cloud = mvf::ReadPointCloudPly(out / model.point_cloud);
      const mvf::GraspCloud seen = mvf::GraspCloudOf(cloud, mvf::LabelCloud(cloud, model, models, options.labels));
      const mvf::GraspPlan ours = mvf::PlanGrasps(model, models, seen, mvf::SceneUp(model, capture.gravity), options.grasps);
      const mvf::GraspPlan ceiling =
          mvf::PlanGrasps(true_scene.model, models, {}, Eigen::Vector3d::UnitZ(), options.grasps);
      for (const auto& [method, plan, scene_model] :
           {std::tuple{methods[0], &ours, &model}, std::tuple{methods[1], &ceiling, &true_scene.model}}) {
        std::map<std::string, Score>& by_kind = scores[clutter_name][method];
        ScorePlan(*plan, *scene_model, models, true_scene,
                  details ? clutter_name + " seed " + std::to_string(seed) + ", " + method : "", &by_kind);
        for (auto& [kind, score] : by_kind) {
          score.plan_s += plan->seconds;
          ++score.scenes;
        }
      }
      std::fprintf(stderr, "%s seed %d done\n", clutter_name.c_str(), seed);
    }
  }
  mvf::TextTable table({"clutter", "method", "objects", "kind", "with a grasp", "top-1 success", "top-5 any",
                        "top-1 collisions", "plan s / scene", "simulation s"});
  for (const std::string& clutter : clutters) {
    for (const std::string& method : methods) {
      for (const auto& [kind, s] : scores[clutter][method]) {
        const double grasped = std::max(1, s.grasped);
        table.AddRow({clutter, method, std::to_string(s.objects), kind,
                      mvf::FormatFixed(static_cast<double>(s.grasped) / std::max(1, s.objects), 3),
                      mvf::FormatFixed(s.top1 / grasped, 3), mvf::FormatFixed(s.top5 / grasped, 3),
                      mvf::FormatFixed(s.collisions / grasped, 3), mvf::FormatFixed(s.plan_s / std::max(1, s.scenes), 3),
                      mvf::FormatFixed(s.simulate_s, 1)});
        json[clutter][method][kind] = {{"objects", s.objects},
                                       {"with_grasp", static_cast<double>(s.grasped) / std::max(1, s.objects)},
                                       {"top1_success", s.top1 / grasped},
                                       {"top5_success", s.top5 / grasped},
                                       {"top1_collisions", s.collisions / grasped},
                                       {"plan_s_per_scene", s.plan_s / std::max(1, s.scenes)},
                                       {"simulation_s", s.simulate_s}};
      }
    }
  }
  std::printf("%d seeds x %zu clutter levels, 60 frames each%s, gripper %s; success over the objects with a grasp\n%s", seeds,
              clutters.size(), real_shapes ? ", real shapes" : "", gripper.c_str(), table.ToString().c_str());
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak memory %.2f GiB\n", usage.ru_maxrss / (1024.0 * 1024.0));
  json["seeds"] = seeds;
  json["gripper"] = gripper;
  json["real_shapes"] = real_shapes;
  mvf::WriteJsonAtomically(json_path, json);
  return 0;
}
