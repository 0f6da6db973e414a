// Level 2 as a stage of `run`: the table and the primitive shapes of the unknown objects from
// Level 1's cloud and depth maps; writes primitives/NNN.ply and, with --debug, the virtual depth
// maps and instance labels in debug/.
#include <cstdio>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "mvf/io/file_stamp.h"
#include "mvf/io/image_io.h"
#include "mvf/io/mesh_io.h"
#include "mvf/io/stage_names.h"
#include "mvf/scene/level_stage.h"
#include "mvf/util/registry_json.h"
#include "mvf/util/timer.h"

namespace mvf {

namespace {

// --debug: Level 2's virtual depth maps and instance labels.
void WriteShapesDebug(const PrimitiveShapesResult& shapes, const std::filesystem::path& out) {
  const std::filesystem::path folder = out / "debug";
  std::filesystem::create_directories(folder);
  tbb::parallel_for(std::size_t{0}, shapes.refinement.views.size(), [&](std::size_t k) {
    const VirtualView& view = shapes.refinement.views[k];
    char raw[64], refined[64], labels[64];
    std::snprintf(raw, sizeof(raw), "virtual_depth_raw_%06d.png", view.frame);
    std::snprintf(refined, sizeof(refined), "virtual_depth_refined_%06d.png", view.frame);
    std::snprintf(labels, sizeof(labels), "instances_%06d.png", view.frame);
    WriteImage(folder / raw, DepthToMillimetres(view.raw_depth));
    WriteImage(folder / refined, DepthToMillimetres(view.depth));
    cv::Mat label(view.depth.size(), CV_8U, cv::Scalar(0));
    if (k < shapes.instances.size()) {
      for (std::size_t i = 0; i < shapes.instances[k].size() && i < 255; ++i) {
        label.setTo(static_cast<int>(i + 1), shapes.instances[k][i].mask);
      }
    }
    WriteImage(folder / labels, label);
  });
}

class PrimitiveShapesStage final : public LevelStage {
 public:
  int Level() const override { return 2; }

  std::vector<std::string> Stages() const override {
    using namespace stage_names;
    return {kDepthRefinement, kSegmentation, kVoting, kFitting, kWriteShapes};
  }

  std::string Key(const RunInputs& inputs) const override {
    std::vector<std::string> parts = OptionsWithStamps(inputs.options.shapes);
    parts.push_back(std::to_string(inputs.options.debug));
    return HashKey(parts);
  }

  void Run(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    result.shapes = EstimatePrimitiveShapes(state->Cloud(), inputs.capture.Cameras(), ModelPoses(result.model),
                                            state->depth_maps, inputs.options.shapes, inputs.progress,
                                            inputs.capture.gravity);
    const PrimitiveShapesResult& shapes = *result.shapes;
    if (shapes.refinement.table) result.model.table_plane = shapes.refinement.table->plane;
    for (const FittedPrimitive& fitted : shapes.primitives) {
      result.model.primitives.push_back({fitted.shape, fitted.score, fitted.views, ""});
    }
    state->RecordStage(stage_names::kDepthRefinement, shapes.refinement_s);
    state->RecordStage(stage_names::kSegmentation, shapes.segmentation_s);
    state->RecordStage(stage_names::kVoting, shapes.voting_s);
    state->RecordStage(stage_names::kFitting, shapes.fitting_s);
  }

  // primitives/NNN.ply: each primitive's segmented points (primitives.ply, the solids, is written
  // after the integration: run_outputs.cc).
  void Write(const RunInputs& inputs, RunState* state) const override {
    PipelineResult& result = state->result;
    Timer timer;
    std::filesystem::remove_all(inputs.out / "primitives");
    for (std::size_t k = 0; k < result.shapes->primitives.size(); ++k) {
      char name[48];
      std::snprintf(name, sizeof(name), "primitives/%03zu.ply", k);
      PointCloud region;
      for (const Eigen::Vector3d& p : result.shapes->primitives[k].points) region.points.push_back(p.cast<float>());
      WritePointCloudPly(inputs.out / name, region);
      result.model.primitives[k].points = name;
    }
    state->RecordTiming(stage_names::kWriteShapes, timer.ElapsedSeconds());
    if (inputs.options.debug) WriteShapesDebug(*result.shapes, inputs.out);
  }

  void Load(const RunInputs&, SceneModel earlier, RunState* state) const override {
    SceneModel& into = state->result.model;
    into.table_plane = earlier.table_plane;
    into.primitives = std::move(earlier.primitives);
    TakeStagesOf(*this, earlier, &into);
  }
};

}  // namespace

const LevelStage& Level2Stage() {
  static const PrimitiveShapesStage stage;
  return stage;
}

}  // namespace mvf
