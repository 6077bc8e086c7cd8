// Quality grouping microbenchmarks (CLAIMS.md SQ, LI, RR, PP; C7, C8, C9, C12):
// whole frames with one subsystem's grouping over the thesis's light ranges, at two
// resolutions, beside the same frame with no grouping named. The CPU cube map renderer
// of reflection.medium alone, on 1 and 2 threads, is cpu_cube_benchmark.cpp.
//
// Frames are timed by the renderer (wall clock, glFinish at both edges; docs/design.md 3)
// and reported as manual time, with FPS as a counter. The scene: the car mesh (1628
// faces) x 4 objects, all lights dynamic, caster distance 20. Names are filter friendly:
//   grouping_frame/<subsystem>.<variant>/lights:L/res:R     R: 0 320x180, 1 640x360
//     shading 1-16 lights, illumination 5-65, reflection 1-16, post 5-25 (the thesis's
//     ranges), and none.<subsystem> (nothing named) over the same lights
// Each runs 3 timed frames after 1 warm-up so the default run stays short; for stable
// medians add --benchmark_repetitions=N. E.g. C7 at 320x180:
//   groupings_benchmark --benchmark_filter='grouping_frame/shading\..*/res:0'
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "frameplan/measure/heap.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/scene/catalog.h"

namespace {

using namespace frameplan;
using namespace frameplan::render;

constexpr std::array<std::array<int, 2>, 2> kResolutions = {{{320, 180}, {640, 360}}};
constexpr int kTimedFrames = 3;

scene::SceneSpec frame_spec(int lights, int res) {
  scene::SceneSpec spec;
  spec.width = kResolutions[static_cast<std::size_t>(res)][0];
  spec.height = kResolutions[static_cast<std::size_t>(res)][1];
  spec.seed = 1;
  spec.mesh = "car";
  spec.objects = 4;
  spec.static_lights = 0;
  spec.dynamic_lights = lights;
  spec.caster_distance = 20;
  return spec;
}

// variant empty: nothing named (the baseline).
void grouping_frame(benchmark::State& state, scene::Subsystem subsystem, std::string variant) {
  scene::SceneSpec spec = frame_spec(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!variant.empty()) spec.effects[subsystem] = scene::EffectChoice{false, variant};
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(PlatformKind::kOsmesa);
  FrameStats stats;
  double frames = 0;
  {
    RendererOptions options;
    options.time_passes = false;
    Renderer renderer(*platform, spec, mesh, options);
    std::int64_t frame = 0;
    renderer.render_frame(frame++, stats);  // warm-up (llvmpipe compiles shaders on first use)
    for (auto _ : state) {
      renderer.render_frame(frame++, stats);
      state.SetIterationTime(stats.frame_ms / 1000.0);
      frames += 1;
    }
    state.counters["lights_shaded"] = stats.groupings.lights_shaded;
    state.counters["passes"] = stats.groupings.passes;
    state.counters["target_bytes"] = static_cast<double>(stats.groupings.render_target_bytes);
    platform->make_current();
  }
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}

struct Range {
  scene::Subsystem subsystem;
  std::vector<int> lights;
};

void register_all() {
  const std::array<Range, 4> ranges = {{
      {scene::Subsystem::kShading, {1, 4, 8, 12, 16}},
      {scene::Subsystem::kIllumination, {5, 25, 45, 55, 65}},
      {scene::Subsystem::kReflection, {1, 4, 7, 12, 16}},
      {scene::Subsystem::kPost, {5, 10, 15, 20, 25}},
  }};
  for (const Range& r : ranges) {
    const std::string name(scene::subsystem_name(r.subsystem));
    std::vector<std::string> variants;
    for (std::string_view v : scene::levels(r.subsystem)) variants.emplace_back(v);
    variants.emplace_back();  // the baseline
    for (const std::string& v : variants) {
      const std::string label = v.empty() ? "grouping_frame/none." + name : "grouping_frame/" + name + "." + v;
      auto* b = benchmark::RegisterBenchmark(label.c_str(), grouping_frame, r.subsystem, v);
      b->ArgNames({"lights", "res"})->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(kTimedFrames);
      for (int res = 0; res < 2; ++res) {
        for (int l : r.lights) b->Args({l, res});
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Frames render with the heap kept resident, as `frameplan bench` renders them
  // (measure/heap.h); the context tells `frameplan db import --benchmark-json`.
  if (!frameplan::measure::keep_heap_resident()) return 1;
  benchmark::AddCustomContext("heap", frameplan::measure::heap_policy());
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
