// The CPU cube map renderer alone, on 1 and 2 threads (reflection.medium; CLAIMS.md RR,
// C9): the six faces of the thesis scene, battleship
// (9664 faces) x 25 objects and 8 lights (SceneScript placement, seed 1), rendered from the
// scripted camera's position at frame 0. Wall-clock time (real time: the work is on
// several threads) and the process's CPU time (all threads); triangles/s and fragments/s
// as rate counters (per wall-clock second).
//   cpu_cube/face:F/threads:T    F: 128 or 256 texels per face edge; T: 1 or 2
// JSON: --benchmark_format=json or --benchmark_out=FILE --benchmark_out_format=json.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "frameplan/render/mesh.h"
#include "frameplan/render/reflection/cpu_cube_renderer.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/scene/scene_spec.h"

namespace {

using namespace frameplan;
using namespace frameplan::render;

void BM_CpuCube(benchmark::State& state) {
  scene::SceneSpec spec;
  spec.seed = 1;
  spec.mesh = "battleship";
  spec.objects = 25;
  spec.static_lights = 0;
  spec.dynamic_lights = 8;
  Mesh mesh = load_mesh(spec.mesh);
  fit_mesh_to_room(mesh, static_cast<float>(spec.room_size));
  const SceneScript script(spec);
  std::vector<PointLight> lights(static_cast<std::size_t>(script.light_count()));
  script.lights(0, lights);
  const CpuCubeScene scene{&mesh, script.objects(), script.room_size(), lights, glm::vec3(0.1f)};
  const glm::vec3 centre = script.camera(0).position;

  CpuCubeRenderer renderer({.face_size = static_cast<int>(state.range(0)),
                            .threads = static_cast<int>(state.range(1))});
  std::vector<std::uint8_t> rgba(renderer.output_bytes());
  renderer.render(scene, centre, rgba);  // first render sizes the buffers
  for (auto _ : state) {
    renderer.render(scene, centre, rgba);
    benchmark::DoNotOptimize(rgba.data());
    benchmark::ClobberMemory();
  }
  const CpuCubeStats stats = renderer.stats();
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["triangles/s"] =
      benchmark::Counter(static_cast<double>(stats.triangles) * iterations, benchmark::Counter::kIsRate);
  state.counters["fragments/s"] =
      benchmark::Counter(static_cast<double>(stats.fragments) * iterations, benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(stats.triangles);
  state.counters["submitted_triangles"] = static_cast<double>(mesh.triangle_count() * spec.objects);
}
BENCHMARK(BM_CpuCube)
    ->Name("cpu_cube")
    ->ArgNames({"face", "threads"})
    ->ArgsProduct({{128, 256}, {1, 2}})
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
