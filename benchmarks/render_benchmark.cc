// Micro benchmark of the Embree renderer: one 640x480 view of ten primitives on a floor.

#include <benchmark/benchmark.h>

#include "mvf/geometry/primitive.h"
#include "mvf/render/renderer.h"

namespace {

void BM_RenderView(benchmark::State& state) {
  mvf::RenderScene scene;
  scene.AddMesh(mvf::Primitive::Cuboid(mvf::Rigid3d({1, 0, 0, 0}, {0, 0, -0.01}), {4, 4, 0.02}).ToMesh(), {1, 100, true});
  for (int i = 0; i < 10; ++i) {
    const mvf::Rigid3d pose({1, 0, 0, 0}, {0.1 * (i % 4) - 0.15, 0.1 * (i / 4) - 0.1, 0.05});
    scene.AddMesh((i % 2 ? mvf::Primitive::Cylinder(pose, 0.03, 0.1) : mvf::Primitive::Cuboid(pose, {0.06, 0.04, 0.1}))
                      .ToMesh(256),
                  {static_cast<std::uint16_t>(i + 2), static_cast<std::uint8_t>(i % 2 ? 3 : 2), true});
  }
  scene.Commit();
  mvf::Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 610;
  camera.cx = 319.5;
  camera.cy = 239.5;
  const mvf::Rigid3d world_from_camera = mvf::LookAt({0.3, -0.4, 0.45}, {0, 0, 0.03}, Eigen::Vector3d::UnitZ());
  mvf::RenderOptions options;
  options.supersampling = static_cast<int>(state.range(0));
  options.shadows = state.range(1) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mvf::RenderView(scene, camera, world_from_camera, options));
  }
  state.counters["pixels/s"] = benchmark::Counter(640.0 * 480, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RenderView)->ArgsProduct({{1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
