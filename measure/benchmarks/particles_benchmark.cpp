// Particle microbenchmarks (thesis 4.3.6, C11: 1500-9000 particles; and 100k-1M):
// the system per level, the update kernel scalar against AVX2, and a STREAM-style triad
// measuring this machine's memory bandwidth in the same binary, so particle updates per
// second can be set against bytes per second (one update moves 56 bytes: 7 floats read,
// 7 written). Rates are per wall-clock second (UseRealTime), so threads count.
//
//   OMP_WAIT_POLICY=passive particles_benchmark --benchmark_repetitions=5
//     --benchmark_report_aggregates_only=true   (one command line)
#include <benchmark/benchmark.h>

#include <vector>

#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/particles/update_kernels.h"

namespace {

using namespace frameplan::sim::particles;

constexpr double kBytesPerUpdate = 56.0;

// n = the very_high count; the level keeps (1 - reduction) of it. Particles live for ever
// (time to live 1e9 s) so the count is constant while timing.
void BM_Particles(benchmark::State& state) {
  const auto level = static_cast<ParticleLevel>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  ParticleSettings s;
  s.level = level;
  s.threads = static_cast<int>(state.range(2));
  ParticleSystem sys(s);
  EmitterSettings e;
  e.rate_per_s = 0;
  e.burst = n;
  e.max_particles = n;
  e.time_to_live_min_s = e.time_to_live_max_s = 1e9;
  e.velocity.kind = VelocityKind::kSphere;
  e.velocity.speed_min_mps = 1;
  e.velocity.speed_max_mps = 5;
  sys.add_emitter(e);
  sys.step(1.0 / 60);
  for (auto _ : state) sys.step(1.0 / 60);
  const auto live = static_cast<double>(sys.count());
  state.counters["particles"] = live;
  state.counters["updates_per_s"] = benchmark::Counter(live, benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * live * kBytesPerUpdate));
  state.SetLabel(std::string(to_string(level)) + " threads=" + std::to_string(s.threads));
}

void ParticleArgs(benchmark::internal::Benchmark* b) {
  for (int threads : {1, 2})
    for (int level = 0; level < 4; ++level)
      for (int n : {1500, 9000, 100000, 1000000}) b->Args({level, n, threads});
  b->ArgNames({"level", "n", "threads"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}
BENCHMARK(BM_Particles)->Apply(ParticleArgs);

// The bare kernel on one thread: scalar (vectorisation off) against AVX2.
template <bool kAvx2>
void BM_UpdateKernel(benchmark::State& state) {
  if (kAvx2 && !avx2_available()) {
    state.SkipWithError("no AVX2/FMA on this CPU");
    return;
  }
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<float> a[7];
  for (auto& v : a) v.assign(n, 1.0f);
  const ParticleSpan span{a[0].data(), a[1].data(), a[2].data(), a[3].data(), a[4].data(), a[5].data(), a[6].data(), n};
  const Motion m{0.0f, -9.81f, 0.0f, 1.0f / 60};
  for (auto _ : state) {
    if constexpr (kAvx2) {
      update_avx2(span, m);
    } else {
      update_scalar(span, m);
    }
    benchmark::ClobberMemory();
  }
  state.counters["updates_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n * kBytesPerUpdate));
}
BENCHMARK_TEMPLATE(BM_UpdateKernel, false)->Arg(9000)->Arg(1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_UpdateKernel, true)->Arg(9000)->Arg(1000000)->Unit(benchmark::kMicrosecond);

// STREAM triad a = b + s c over doubles, bytes counted as STREAM does (24 per element).
void BM_StreamTriad(benchmark::State& state) {
  const auto n = static_cast<std::int64_t>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  std::vector<double> a(static_cast<std::size_t>(n), 0.0), b(static_cast<std::size_t>(n), 1.0),
      c(static_cast<std::size_t>(n), 2.0);
  double* pa = a.data();
  const double* pb = b.data();
  const double* pc = c.data();
  const double scalar = 3.0;
  for (auto _ : state) {
#pragma omp parallel for simd schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < n; ++i) pa[i] = pb[i] + scalar * pc[i];
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * n * 24);
  state.SetLabel("threads=" + std::to_string(threads));
}
// n = 1.5M: 36 MB, the working set of the 1M-particle system (9 float arrays of 4 MB);
// n = 8M: 192 MB, past the caches.
BENCHMARK(BM_StreamTriad)
    ->Args({1500000, 1})
    ->Args({1500000, 2})
    ->Args({1 << 23, 1})
    ->Args({1 << 23, 2})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
