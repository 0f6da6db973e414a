// `import mvfusion` (pybind11, Debian's python3-pybind11): run the pipeline and load its results
// from Python, with poses and clouds as numpy arrays.
//
//   model = mvfusion.run("capture", "out", levels=[1, 2, 3], config={"recon": {...}})
//   model = mvfusion.load("out")
//   model.frames[0].world_from_camera    # 4x4 float64
//   points, colors = model.point_cloud()  # (N, 3) float32 each
//   model.grasps[0].grasps[0].world_from_gripper  # the best grasp of the first object, 4x4
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <nlohmann/json.hpp>

#include "mvf/grasp/grasps_json.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/scene_model.h"
#include "mvf/scene/pipeline.h"
#include "mvf/scene/pipeline_options.h"
#include "mvf/util/version.h"

namespace py = pybind11;

namespace mvf {
namespace {

// A run's scene model with the folder it came from (for its files, read on demand).
struct LoadedScene {
  std::filesystem::path out;
  SceneModel model;
  GraspPlan grasps;  // OUT/grasps.json where the model names it
};

nlohmann::json ToJson(const py::handle& value) {
  // Python's own json module turns the config into text, which nlohmann reads: no hand-written
  // conversion of Python objects.
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(value).cast<std::string>());
}

py::array_t<float> Rows(const std::vector<Eigen::Vector3f>& values) {
  py::array_t<float> array({static_cast<py::ssize_t>(values.size()), py::ssize_t{3}});
  auto view = array.mutable_unchecked<2>();
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (int c = 0; c < 3; ++c) view(static_cast<py::ssize_t>(i), c) = values[i][c];
  }
  return array;
}

LoadedScene Load(const std::filesystem::path& out) {
  LoadedScene scene{out, ReadSceneModel(out / "scene_model.json"), {}};
  if (!scene.model.grasps.empty()) scene.grasps = ReadGraspPlan(out / scene.model.grasps);
  return scene;
}

}  // namespace
}  // namespace mvf

PYBIND11_MODULE(mvfusion, m) {
  using namespace mvf;
  m.doc() = "mvfusion: multi-level scene understanding of a tabletop from a robot's wrist-camera images";
  m.attr("__version__") = std::string(ProgramVersion());

  py::class_<SceneFrame>(m, "Frame")
      .def_readonly("image", &SceneFrame::image)
      .def_property_readonly("world_from_camera", [](const SceneFrame& f) { return f.world_from_camera.ToMatrix(); })
      .def_readonly("depth_map", &SceneFrame::depth_map)
      .def_property_readonly("registered", [](const SceneFrame& f) { return f.registration.registered; })
      .def_property_readonly("keyframe", [](const SceneFrame& f) { return f.registration.keyframe; })
      .def_property_readonly("registration_note", [](const SceneFrame& f) { return f.registration.note; });
  py::class_<ScenePrimitive>(m, "Primitive")
      .def_property_readonly("type", [](const ScenePrimitive& p) { return p.shape.type == Primitive::Type::kCuboid ? "cuboid" : "cylinder"; })
      .def_property_readonly("world_from_shape", [](const ScenePrimitive& p) { return p.shape.world_from_shape.ToMatrix(); })
      .def_property_readonly("size", [](const ScenePrimitive& p) { return Eigen::Vector3d(p.shape.size); },
                             "cuboid: edge lengths along x, y, z; cylinder: (2 r, 2 r, height); metres")
      .def_readonly("score", &ScenePrimitive::score)
      .def_readonly("views", &ScenePrimitive::views);
  py::class_<SceneObject>(m, "Object")
      .def_readonly("name", &SceneObject::name)
      .def_property_readonly("world_from_object", [](const SceneObject& o) { return o.world_from_object.ToMatrix(); })
      .def_readonly("score", &SceneObject::score)
      .def_readonly("views", &SceneObject::views)
      .def_readonly("detector", &SceneObject::detector);
  py::class_<Grasp>(m, "Grasp")
      .def_property_readonly("world_from_gripper", [](const Grasp& g) { return g.world_from_gripper.ToMatrix(); },
                             "4x4: the gripper frame (z the approach, y the closing axis; docs/formats.md)")
      .def_property_readonly("world_from_pre_grasp", [](const Grasp& g) { return g.world_from_pre_grasp.ToMatrix(); })
      .def_property_readonly("world_from_retreat", [](const Grasp& g) { return g.world_from_retreat.ToMatrix(); })
      .def_readonly("opening", &Grasp::opening)
      .def_readonly("width", &Grasp::width)
      .def_readonly("quality", &Grasp::quality)
      .def_readonly("robustness", &Grasp::robustness)
      .def_property_readonly("score", &Grasp::score);
  py::class_<ObjectGrasps>(m, "ObjectGrasps")
      .def_readonly("object", &ObjectGrasps::object)
      .def_readonly("kind", &ObjectGrasps::kind)
      .def_readonly("index", &ObjectGrasps::index)
      .def_readonly("grasps", &ObjectGrasps::grasps, "ranked, best first; empty where none is collision-free");
  py::class_<LoadedScene>(m, "SceneModel")
      .def_property_readonly("out", [](const LoadedScene& s) { return s.out; })
      .def_property_readonly("frames", [](const LoadedScene& s) { return s.model.frames; })
      .def_property_readonly("primitives", [](const LoadedScene& s) { return s.model.primitives; })
      .def_property_readonly("objects", [](const LoadedScene& s) { return s.model.objects; })
      .def_property_readonly("grasps", [](const LoadedScene& s) { return s.grasps.objects; },
                             "the grasps of every object (OUT/grasps.json), in the order of primitives then objects; "
                             "empty without Level 2 or 3")
      .def_property_readonly("levels", [](const LoadedScene& s) { return s.model.levels; })
      .def_property_readonly("timings_s", [](const LoadedScene& s) { return s.model.timings_s; })
      .def_property_readonly("table_plane", [](const LoadedScene& s) -> std::optional<Eigen::Vector4d> { return s.model.table_plane; },
                             "(n, d) with n.x + d = 0, unit n pointing up; None without Level 2")
      .def(
          "point_cloud",
          [](const LoadedScene& s) {
            if (s.model.point_cloud.empty()) throw std::runtime_error(s.out.string() + ": no dense cloud (Level 1 did not run)");
            const PointCloud cloud = ReadPointCloudPly(s.out / s.model.point_cloud);
            return py::make_tuple(Rows(cloud.points), Rows(cloud.colors));
          },
          "the dense cloud: (points, colours), (N, 3) float32 arrays, world frame, colours in [0, 1]")
      .def("__repr__", [](const LoadedScene& s) {
        return "<mvfusion.SceneModel " + s.out.string() + ": " + std::to_string(s.model.frames.size()) + " frames, " +
               std::to_string(s.model.primitives.size()) + " primitives, " + std::to_string(s.model.objects.size()) + " objects>";
      });

  m.def("load", &Load, py::arg("out"), "the scene model of a finished run in folder `out`");
  m.def(
      "run",
      [](const std::filesystem::path& capture, const std::filesystem::path& out, std::optional<std::vector<int>> levels,
         const py::object& config) {
        PipelineOptions options = config.is_none() ? PipelineOptions() : PipelineOptionsFromJson(ToJson(config), "config");
        if (levels) options.levels = *levels;
        std::string why;
        if (!options.Check(&why)) throw std::invalid_argument("options: " + why);
        {
          py::gil_scoped_release release;  // the run takes every core; Python threads go on meanwhile
          RunPipeline(capture, out, options);
        }
        return Load(out);
      },
      py::arg("capture"), py::arg("out"), py::arg("levels") = py::none(), py::arg("config") = py::none(),
      "run the pipeline on `capture`, writing `out` (as `mvfusion run`); `config` is the JSON --config reads, as a dict");
}
