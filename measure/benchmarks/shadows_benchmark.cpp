// Shadow algorithm microbenchmarks (CLAIMS.md SH, C1-C6): whole frames with each
// algorithm over lights, meshes, resolutions and static/dynamic lights, and the CPU
// kernels alone (silhouettes scalar vs SSE2, octree build and query, McCool edge detection,
// Thakur's angular-table build).
//
// Frames are timed by the renderer (wall clock, glFinish at both edges; docs/design.md 3) and
// reported as manual time, with FPS as a counter. Names are filter friendly:
//   shadow_frame/<variant>/lights:L/mesh:M/res:R/dynamic:D   (variants: factory.h)
//   silhouette/{scalar,sse2}/mesh:M, octree/{build,query}/mesh:M, mccool/edges/size:S,
//   thakur/table/mesh:M/size:S (one light, one caster: clear + ridge edges + spans)
//   shadow_fit/<variant>/fit:F/scene:S   the map-based algorithms with their maps fitted
//     to the casters (F 1) or the whole cube (F 0), in one run so the ratio holds:
//     S 0 the scripted reference layout (1 car, 4 dynamic lights, 640x360),
//     S 1 125 cars around 8 lights (the casters fill every cube face: fitting can only cost)
//     M: 0 tiger (599, open), 1 car (1628), 2 shapes (4136), 3 battleship (9664)
//     R: 0 320x180, 1 640x360;  D: 0 all lights static, 1 all dynamic
// The full product is long; e.g. the C1 comparison at 320x180:
//   shadows_benchmark --benchmark_filter='shadow_frame/(depth_fail|octree_sse)/lights:(1|8|16)/mesh:1/res:0/dynamic:0'
// JSON: --benchmark_format=json or --benchmark_out=FILE --benchmark_out_format=json.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>

#include "frameplan/measure/heap.h"
#include "frameplan/render/edge_adjacency.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/platform.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/shadows/angular_table.h"
#include "frameplan/render/scene_script.h"
#include "frameplan/render/shadows/depth_edges.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/render/shadows/octree.h"
#include "frameplan/render/shadows/silhouette.h"

namespace {

using namespace frameplan;
using namespace frameplan::render;

constexpr std::array<const char*, 4> kMeshes = {"tiger", "car", "shapes", "battleship"};
constexpr std::array<std::array<int, 2>, 2> kResolutions = {{{320, 180}, {640, 360}}};

scene::SceneSpec frame_spec(int lights, int mesh, int res, bool dynamic) {
  scene::SceneSpec spec;
  spec.width = kResolutions[static_cast<std::size_t>(res)][0];
  spec.height = kResolutions[static_cast<std::size_t>(res)][1];
  spec.seed = 1;
  spec.mesh = kMeshes[static_cast<std::size_t>(mesh)];
  spec.objects = 1;
  spec.static_lights = dynamic ? 0 : lights;
  spec.dynamic_lights = dynamic ? lights : 0;
  spec.caster_distance = 20;
  return spec;
}

void shadow_frame(benchmark::State& state, std::string variant) {
  const scene::SceneSpec spec = frame_spec(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                                           static_cast<int>(state.range(2)), state.range(3) != 0);
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(PlatformKind::kOsmesa);
  FrameStats stats;
  double frames = 0;
  {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant);
    RendererOptions options;
    options.time_passes = false;
    Renderer renderer(*platform, spec, mesh, options);
    renderer.set_shadow_technique(technique.get());
    std::int64_t frame = 0;
    renderer.render_frame(frame++, stats);  // warm-up (octree_sse builds static volumes here)
    for (auto _ : state) {
      renderer.render_frame(frame++, stats);
      state.SetIterationTime(stats.frame_ms / 1000.0);
      frames += 1;
    }
    state.counters["silhouette_edges"] = static_cast<double>(stats.counters.silhouette_edges);
    state.counters["volume_triangles"] = static_cast<double>(stats.counters.shadow_volume_triangles);
    state.counters["shadow_draw_calls"] = static_cast<double>(stats.counters.shadow_draw_calls);
    platform->make_current();
  }
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}

// The map fitting's cost: the same frames with ShadowSettings::fit_maps on and off.
void shadow_fit(benchmark::State& state, std::string variant) {
  scene::SceneSpec spec = frame_spec(4, 1, 1, true);
  if (state.range(1) == 1) {
    spec.objects = 125;
    spec.static_lights = 8;
    spec.dynamic_lights = 0;
    spec.caster_distance = 45;
  }
  ShadowSettings settings;
  settings.fit_maps = state.range(0) != 0;
  const Mesh mesh = load_mesh(spec.mesh);
  std::unique_ptr<Platform> platform = create_platform(PlatformKind::kOsmesa);
  FrameStats stats;
  {
    std::unique_ptr<ShadowTechnique> technique = make_shadow_technique(variant, settings);
    RendererOptions options;
    options.time_passes = false;
    Renderer renderer(*platform, spec, mesh, options);
    renderer.set_shadow_technique(technique.get());
    std::int64_t frame = 0;
    renderer.render_frame(frame++, stats);
    for (auto _ : state) {
      renderer.render_frame(frame++, stats);
      state.SetIterationTime(stats.frame_ms / 1000.0);
    }
    state.counters["shadow_draw_calls"] = static_cast<double>(stats.counters.shadow_draw_calls);
    platform->make_current();
  }
}

struct KernelInput {
  Mesh mesh;
  EdgeAdjacency adjacency;
  FacePlanes planes;
  SilhouetteEdges edges;
};

const KernelInput& kernel_input(int mesh_index) {
  static std::array<std::unique_ptr<KernelInput>, 4> cache;
  auto& slot = cache[static_cast<std::size_t>(mesh_index)];
  if (!slot) {
    slot = std::make_unique<KernelInput>();
    slot->mesh = make_builtin_mesh(kMeshes[static_cast<std::size_t>(mesh_index)]);
    fit_mesh_to_room(slot->mesh, 100.0f);
    slot->adjacency = build_edge_adjacency(slot->mesh);
    slot->planes = make_face_planes(slot->mesh.positions, slot->mesh.triangles);
    slot->edges = make_silhouette_edges(slot->mesh, slot->adjacency);
  }
  return *slot;
}

void silhouette(benchmark::State& state, SilhouetteKernel kernel) {
  const KernelInput& in = kernel_input(static_cast<int>(state.range(0)));
  const bool two_sided = !in.adjacency.closed_and_oriented();
  std::vector<std::uint8_t> lit;
  std::vector<SilhouetteEdge> out;
  out.reserve(in.edges.f0.size());
  float t = 0;
  for (auto _ : state) {
    const glm::vec3 light(20.0f * std::cos(t), 15.0f, 20.0f * std::sin(t));
    t += 0.01f;
    benchmark::DoNotOptimize(extract_silhouette(kernel, in.planes, in.edges, light, two_sided, lit, out));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(in.mesh.triangles.size()));
}

// A light's finite volume (as octree_sse builds it), for the octree kernels.
std::vector<glm::vec4> volume_triangles(int mesh_index) {
  const KernelInput& in = kernel_input(mesh_index);
  const glm::vec3 light(6, 20, -5);
  std::vector<std::uint8_t> lit;
  std::vector<SilhouetteEdge> sil;
  extract_silhouette(SilhouetteKernel::kSse2, in.planes, in.edges, light, false, lit, sil);
  std::vector<glm::vec4> v;
  auto far = [&](glm::vec3 p) { return glm::vec4(p + glm::normalize(p - light) * 180.0f, 1.0f); };
  for (const SilhouetteEdge& s : sil) {
    const Edge& e = in.adjacency.edges[s.edge];
    const glm::vec3 a = in.mesh.positions[e.v0], b = in.mesh.positions[e.v1];
    v.insert(v.end(), {glm::vec4(b, 1), glm::vec4(a, 1), far(a), glm::vec4(b, 1), far(a), far(b)});
  }
  for (std::size_t f = 0; f < in.mesh.triangles.size(); ++f) {
    if (!lit[f]) continue;
    for (int k = 0; k < 3; ++k) v.push_back(glm::vec4(in.mesh.positions[in.mesh.triangles[f][k]], 1));
    for (int k = 2; k >= 0; --k) v.push_back(far(in.mesh.positions[in.mesh.triangles[f][k]]));
  }
  return v;
}

void octree_build(benchmark::State& state) {
  const std::vector<glm::vec4> v = volume_triangles(static_cast<int>(state.range(0)));
  TriangleOctree octree;
  std::vector<glm::vec4> sorted;
  for (auto _ : state) {
    octree.build(v, 64, 6, sorted);
    benchmark::DoNotOptimize(sorted.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(v.size() / 3));
}

void octree_query(benchmark::State& state) {
  const std::vector<glm::vec4> v = volume_triangles(static_cast<int>(state.range(0)));
  TriangleOctree octree;
  std::vector<glm::vec4> sorted;
  octree.build(v, 64, 6, sorted);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  ranges.reserve(4096);
  float t = 0;
  for (auto _ : state) {
    const glm::vec3 eye(30.0f * std::cos(t), 5.0f, 30.0f * std::sin(t));
    t += 0.05f;
    const auto planes = frustum_side_planes(
        glm::perspective(glm::radians(60.0f), 16.0f / 9.0f, 0.05f, 200.0f) *
        glm::lookAt(eye, glm::vec3(0, -10, 0), glm::vec3(0, 1, 0)));
    ranges.clear();
    benchmark::DoNotOptimize(octree.query(planes, ranges));
  }
}

// McCool's edge detection on one face of a depth map: a blob of occluder with a slope
// and a step, `size`^2 texels.
void mccool_edges(benchmark::State& state) {
  const int size = static_cast<int>(state.range(0));
  std::vector<float> face(static_cast<std::size_t>(size) * size, kNoOccluder);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < size; ++i) {
      const float x = (static_cast<float>(i) / size - 0.5f), y = (static_cast<float>(j) / size - 0.5f);
      if (x * x + y * y < 0.12f) face[static_cast<std::size_t>(j) * size + i] = 10.0f + x + (x > 0.1f ? 3.0f : 0.0f);
    }
  }
  std::vector<std::uint8_t> cells;
  for (auto _ : state) benchmark::DoNotOptimize(detect_depth_edges(face, size, 4.0f, cells));
  state.SetItemsProcessed(state.iterations() * size * size);
}

// Thakur's light-centred angular table for one light and one caster: clearing the six
// faces, the ridge edges, and rasterising the lit faces' spans (what mark_shadow does per
// light and object before the upload).
void thakur_table(benchmark::State& state) {
  const KernelInput& in = kernel_input(static_cast<int>(state.range(0)));
  AngularTable table(in.mesh, in.adjacency, static_cast<int>(state.range(1)));
  const glm::mat4 world(1.0f);
  float t = 0;
  std::int64_t spans = 0;
  for (auto _ : state) {
    const glm::vec3 light(30.0f * std::cos(t), 20.0f, 30.0f * std::sin(t));
    t += 0.01f;
    table.clear();
    benchmark::DoNotOptimize(table.add_caster(world, light));
    spans += table.spans();
  }
  state.counters["spans"] = benchmark::Counter(static_cast<double>(spans), benchmark::Counter::kAvgIterations);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(in.mesh.triangles.size()));
}

}  // namespace

int main(int argc, char** argv) {
  // Frames render with the heap kept resident, as `frameplan bench` renders them
  // (measure/heap.h); the context tells `frameplan db import --benchmark-json`.
  if (!frameplan::measure::keep_heap_resident()) return 1;
  benchmark::AddCustomContext("heap", frameplan::measure::heap_policy());
  for (std::string_view v : implemented_shadow_variants()) {
    benchmark::RegisterBenchmark(("shadow_frame/" + std::string(v)).c_str(), shadow_frame, std::string(v))
        ->ArgsProduct({{1, 2, 4, 8, 12, 16}, {0, 1, 2, 3}, {0, 1}, {0, 1}})
        ->ArgNames({"lights", "mesh", "res", "dynamic"})
        ->UseManualTime()
        ->MinTime(0.2)
        ->Unit(benchmark::kMillisecond);
  }
  for (const char* v : {"shadow_map", "chan_durand", "mccool", "thakur"}) {
    benchmark::RegisterBenchmark(("shadow_fit/" + std::string(v)).c_str(), shadow_fit, std::string(v))
        ->ArgsProduct({{0, 1}, {0, 1}})
        ->ArgNames({"fit", "scene"})
        ->UseManualTime()
        ->MinTime(0.5)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("silhouette/scalar", silhouette, SilhouetteKernel::kScalar)
      ->DenseRange(0, 3)->ArgName("mesh")->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("silhouette/sse2", silhouette, SilhouetteKernel::kSse2)
      ->DenseRange(0, 3)->ArgName("mesh")->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("octree/build", octree_build)->DenseRange(0, 3)->ArgName("mesh")
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("octree/query", octree_query)->DenseRange(0, 3)->ArgName("mesh")
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("mccool/edges", mccool_edges)->RangeMultiplier(2)->Range(64, 512)
      ->ArgName("size")->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("thakur/table", thakur_table)->ArgsProduct({{0, 1, 2, 3}, {128, 256, 512}})
      ->ArgNames({"mesh", "size"})->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
