// GPU physics and particles against the CPU paths, in one binary and one run
// (thesis 4.3.5-4.3.6, claims C10 "CPU physics beats GPU physics" and C11).
//
//   BM_Physics<Cpu|Gpu>/level/n  the sphere-room scene (physics/scenes.h, seed 1, 100 m
//       room, 60 Hz) at n = 25, 125, 1000, 10000: 30 warm-up steps, then a fixed 120 timed
//       steps (the same 2 s of motion for both paths). GPU steps are followed by glFinish,
//       so the time is the GPU's work, not its queueing. CPU: OpenMP default thread count.
//   BM_PhysicsBoxes<Cpu|Gpu>/level/n  the boxes scene: the same sphere-room bodies with every
//       second one an oriented box of half extents (0.3, 0.3, 0.25) (physics/scenes.h
//       BoxRoomScene, shared with the accuracy rows and the tests) at n = 25, 125, 1000, timed
//       as above.
//   BM_GpuParticles/level/n      the GPU particle system at n = 1500, 9000, 100k, 1M (the
//       very_high count; the level keeps 1 - reduction of it), immortal particles; each step
//       reads the live counters back, so it is synchronous. bytes_per_second counts 72 bytes
//       per particle update (32 read + 32 written + 4 + 4 id, gpu_particles.h).
//   BM_GpuStreamTriad/n          a[i] = b[i] + s c[i] as a compute shader over 12 bytes per
//       element: the bandwidth the same device reaches, to set particle bytes/s against.
// On llvmpipe the "GPU" is Mesa running the shaders on the CPU's cores (LP_NUM_THREADS).
//
//   OMP_WAIT_POLICY=passive build/<dir>/measure/gpu_sim_benchmark   (one command line)
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "frameplan/render/gpu_stream_triad.h"
#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace {

namespace sph = frameplan::sim::physics;
namespace sp = frameplan::sim::particles;
using frameplan::render::Platform;

constexpr double kDt = 1.0 / 60;
constexpr int kWarmSteps = 30;
constexpr int kTimedSteps = 120;

Platform& platform() {
  static std::unique_ptr<Platform> p = frameplan::render::create_platform(frameplan::render::PlatformKind::kOsmesa);
  p->make_current();
  return *p;
}

sph::SphereRoomScene scene_for(int n) {
  sph::SphereRoomScene s;
  s.bodies = n;
  s.seed = 1;
  return s;
}

// The bodies of one benchmark: the sphere room of n bodies, or the box room over it.
std::vector<sph::BodyDesc> bodies_for(int n, bool boxes) {
  if (!boxes) return sph::sphere_room_bodies(scene_for(n));
  sph::BoxRoomScene scene;
  scene.room = scene_for(n);
  return sph::box_room_bodies(scene);
}

// Level and n from the arguments; the room of scene_for(n).
sph::PhysicsSettings settings_for(const benchmark::State& state) {
  sph::PhysicsSettings s;
  s.level = static_cast<sph::PhysicsLevel>(state.range(0));
  s.room_size_m = scene_for(static_cast<int>(state.range(1))).room_size_m;
  return s;
}

void time_cpu(benchmark::State& state, bool boxes) {
  const sph::PhysicsSettings s = settings_for(state);
  const int n = static_cast<int>(state.range(1));
  sph::World w(s);
  for (const sph::BodyDesc& b : bodies_for(n, boxes)) w.add_body(b);
  for (int k = 0; k < kWarmSteps; ++k) w.step(kDt);
  for (auto _ : state) w.step(kDt);
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel(std::string(boxes ? "cpu boxes " : "cpu ") +
                 std::string(sph::to_string(s.level)));
}

void time_gpu(benchmark::State& state, bool boxes) {
  const sph::PhysicsSettings s = settings_for(state);
  const int n = static_cast<int>(state.range(1));
  frameplan::render::physics::GpuWorld w(platform(), s, bodies_for(n, boxes));
  for (int k = 0; k < kWarmSteps; ++k) w.step(kDt);
  w.finish();
  for (auto _ : state) {
    w.step(kDt);
    w.finish();
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["overflowed_contacts"] = static_cast<double>(w.overflowed_contacts());
  state.SetLabel(std::string(boxes ? "gpu boxes " : "gpu ") +
                 std::string(sph::to_string(s.level)));
}

void BM_PhysicsCpu(benchmark::State& state) { time_cpu(state, false); }
void BM_PhysicsGpu(benchmark::State& state) { time_gpu(state, false); }
void BM_PhysicsBoxesCpu(benchmark::State& state) { time_cpu(state, true); }
void BM_PhysicsBoxesGpu(benchmark::State& state) { time_gpu(state, true); }

void BoxesArgs(benchmark::internal::Benchmark* b) {
  for (int level = 0; level < 4; ++level)
    for (int n : {25, 125, 1000}) b->Args({level, n});
  b->ArgNames({"level", "n"})->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(kTimedSteps);
}
BENCHMARK(BM_PhysicsBoxesCpu)->Apply(BoxesArgs);
BENCHMARK(BM_PhysicsBoxesGpu)->Apply(BoxesArgs);

void PhysicsArgs(benchmark::internal::Benchmark* b) {
  for (int level = 0; level < 4; ++level)
    for (int n : {25, 125, 1000, 10000}) b->Args({level, n});
  b->ArgNames({"level", "n"})->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(kTimedSteps);
}
BENCHMARK(BM_PhysicsCpu)->Apply(PhysicsArgs);
BENCHMARK(BM_PhysicsGpu)->Apply(PhysicsArgs);

void BM_GpuParticles(benchmark::State& state) {
  sp::ParticleSettings s;
  s.level = static_cast<sp::ParticleLevel>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  frameplan::render::particles::GpuParticleSystem sys(platform(), s);
  sp::EmitterSettings e;
  e.rate_per_s = 0;
  e.burst = n;
  e.max_particles = n;
  e.time_to_live_min_s = e.time_to_live_max_s = 1e9;
  e.velocity.kind = sp::VelocityKind::kSphere;
  e.velocity.speed_min_mps = 1;
  e.velocity.speed_max_mps = 5;
  sys.add_emitter(e);
  sys.step(kDt);
  for (auto _ : state) sys.step(kDt);
  const auto live = static_cast<double>(sys.count());
  state.counters["particles"] = live;
  state.counters["updates_per_s"] = benchmark::Counter(live, benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(
      static_cast<std::int64_t>(static_cast<double>(state.iterations()) * live * frameplan::render::particles::kGpuBytesPerUpdate));
  state.SetLabel("gpu " + std::string(sp::to_string(s.level)));
}
void ParticleArgs(benchmark::internal::Benchmark* b) {
  for (int level = 0; level < 4; ++level)
    for (int n : {1500, 9000, 100000, 1000000}) b->Args({level, n});
  b->ArgNames({"level", "n"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}
BENCHMARK(BM_GpuParticles)->Apply(ParticleArgs);

void BM_GpuStreamTriad(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  frameplan::render::GpuStreamTriad triad(platform(), n);
  triad.run(3.0f);
  if (triad.element(n - 1) != 1.0f + 3.0f * 2.0f) {
    state.SkipWithError("triad result is wrong");
    return;
  }
  for (auto _ : state) triad.run(3.0f);
  state.SetBytesProcessed(static_cast<std::int64_t>(static_cast<double>(state.iterations()) * static_cast<double>(n) *
                                                    frameplan::render::GpuStreamTriad::kBytesPerElement));
}
// 3 x 4 MB (cache-resident on large-L3 hosts) and 3 x 64 MB (past every cache; 1M GPU
// particles touch 72 MB per step).
BENCHMARK(BM_GpuStreamTriad)->ArgName("n")->Arg(1 << 20)->Arg(1 << 24)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
