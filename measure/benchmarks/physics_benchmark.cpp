// Physics microbenchmarks (thesis 4.3.5, C10: 25-125 interacting objects; and
// 1000-10000), every level of ours against the peer (Bullet) on the same scene: N spheres in
// the 100 m room (physics/scenes.h), 60 Hz steps.
//
// Each benchmark warms the scene for 30 steps, snapshots it, and times single steps; every
// 120 steps it restores the snapshot (untimed), so all runs time the same stretch of motion.
// Rates are per wall-clock second (UseRealTime). Accuracy rides along as counters (untimed): pos_err_m = RMS position
// error after 0.25 s against our very_high at dt/16 (the accuracy report's reference), and
// for Bullet also self_err_m, against Bullet itself at dt/16. forks_per_step counts the
// phases that ran on more than one thread (one OpenMP fork/join each) over those 0.25 s: work
// that does not depend on the machine's load (world.cpp decides it from the work per phase);
// serial_share is the share of timed steps that the thread tuner ran on one thread instead
// (it does depend on the load: world.h).
//
//   OMP_WAIT_POLICY=passive physics_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true   (one command line)
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"
#ifdef FRAMEPLAN_HAVE_BULLET
#include "bullet_sphere_room.h"
#endif

namespace {

using frameplan::sim::Vec3;
using namespace frameplan::sim::physics;

constexpr double kDt = 1.0 / 60;
constexpr int kWarmSteps = 30;
constexpr int kResetEvery = 120;
constexpr int kAccuracySteps = 15;  // 0.25 s

SphereRoomScene scene_for(int n) {
  SphereRoomScene s;
  s.bodies = n;
  s.seed = 1;
  return s;
}

template <typename W>
double rms_error(const W& w, const World& ref) {
  double s = 0;
  const std::size_t n = ref.body_count();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = w.position(static_cast<BodyId>(i)) - ref.position(static_cast<BodyId>(i));
    s += dot(d, d);
  }
  return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

// Our very_high at dt/16 after warm-up + 0.25 s, one per N.
const World& reference(int n) {
  static std::map<int, std::unique_ptr<World>> cache;
  auto& slot = cache[n];
  if (!slot) {
    PhysicsSettings s;
    slot = std::make_unique<World>(make_sphere_room(scene_for(n), s));
    for (int k = 0; k < (kWarmSteps + kAccuracySteps) * 16; ++k) slot->step(kDt / 16);
  }
  return *slot;
}

void BM_Physics(benchmark::State& state) {
  const auto level = static_cast<PhysicsLevel>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  PhysicsSettings s;
  s.level = level;
  s.threads = static_cast<int>(state.range(2));
  {
    World w = make_sphere_room(scene_for(n), s);
    for (int k = 0; k < kWarmSteps; ++k) w.step(kDt);
    w.reset_counters();
    for (int k = 0; k < kAccuracySteps; ++k) w.step(kDt);
    state.counters["pos_err_m"] = rms_error(w, reference(n));
    state.counters["forks_per_step"] = static_cast<double>(w.counters().parallel_regions) / kAccuracySteps;
  }
  World start = make_sphere_room(scene_for(n), s);
  for (int k = 0; k < kWarmSteps; ++k) start.step(kDt);
  World w = start;
  int since_reset = 0;
  std::uint64_t serial_steps = 0;  // steps the thread tuner ran on one thread
  for (auto _ : state) {
    w.step(kDt);
    if (++since_reset == kResetEvery) {
      state.PauseTiming();
      serial_steps += w.counters().serial_steps - start.counters().serial_steps;
      w = start;
      since_reset = 0;
      state.ResumeTiming();
    }
  }
  serial_steps += w.counters().serial_steps - start.counters().serial_steps;
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["contacts"] = static_cast<double>(w.contact_count());
  state.counters["serial_share"] = static_cast<double>(serial_steps) / static_cast<double>(state.iterations());
  state.SetLabel(std::string(to_string(level)) + " threads=" + std::to_string(s.threads));
}

void PhysicsArgs(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (int level = 0; level < 4; ++level)
      for (int n : {25, 125, 1000, 10000}) b->Args({level, n, threads});
  b->ArgNames({"level", "n", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}
BENCHMARK(BM_Physics)->Apply(PhysicsArgs);

#ifdef FRAMEPLAN_HAVE_BULLET
using frameplan::sim::peer::BulletSphereRoom;

void BM_Bullet(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const PhysicsSettings s;
  const auto bodies = sphere_room_bodies(scene_for(n));
  static std::map<int, std::pair<double, double>> errors;  // once per N: (pos_err, self_err)
  if (!errors.count(n)) {
    BulletSphereRoom w(bodies, s), fine(bodies, s);
    for (int k = 0; k < kWarmSteps + kAccuracySteps; ++k) w.step(kDt);
    for (int k = 0; k < (kWarmSteps + kAccuracySteps) * 16; ++k) fine.step(kDt / 16);
    double e = 0;
    for (std::size_t i = 0; i < w.body_count(); ++i) {
      const Vec3 d = w.position(i) - fine.position(i);
      e += dot(d, d);
    }
    errors[n] = {rms_error(w, reference(n)), std::sqrt(e / static_cast<double>(n))};
  }
  state.counters["pos_err_m"] = errors[n].first;
  state.counters["self_err_m"] = errors[n].second;
  auto fresh = [&] {
    auto w = std::make_unique<BulletSphereRoom>(bodies, s);
    for (int k = 0; k < kWarmSteps; ++k) w->step(kDt);
    return w;
  };
  auto w = fresh();
  int since_reset = 0;
  for (auto _ : state) {
    w->step(kDt);
    if (++since_reset == kResetEvery) {
      state.PauseTiming();
      w = fresh();
      since_reset = 0;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.SetLabel("bullet (10 iterations, 1 thread)");
}
BENCHMARK(BM_Bullet)->ArgName("n")->Arg(25)->Arg(125)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
