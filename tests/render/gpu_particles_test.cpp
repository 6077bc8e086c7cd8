// GPU particles (compute shader) against the CPU particle system for the same seed.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>

#include "frameplan/render/particles/gpu_particles.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/particles/particle_system.h"

namespace frameplan::render::particles {
namespace {

namespace sp = sim::particles;

// Position tolerance after 120 steps: both paths do the same float operations (the CPU
// kernel's constants, one fused multiply-add), so differences come only from how llvmpipe
// rounds; 1e-5 m is about 40 float ulps at the 2 m half room (measured: under 1e-6).
constexpr double kPositionTolerance = 1e-5;
constexpr double kVelocityTolerance = 1e-5;

std::unique_ptr<Platform>& platform() {
  static std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  p->make_current();
  return p;
}

sp::EmitterSettings sparks() {
  sp::EmitterSettings e;
  e.name = "sparks";
  e.position_m = {0.0, 0.5, 0.0};
  e.spawn_half_extents_m = {0.2, 0.2, 0.2};
  e.rate_per_s = 3000;
  e.burst = 500;
  e.time_to_live_min_s = 0.3;
  e.time_to_live_max_s = 1.5;
  e.velocity.kind = sp::VelocityKind::kSphere;
  e.velocity.mean_mps = {0.0, 2.0, 0.0};
  e.velocity.speed_min_mps = 1.0;
  e.velocity.speed_max_mps = 6.0;
  e.size_m = 0.05;
  e.max_particles = 4000;
  e.collide_with_room = true;  // the 4 m room below: many bounces
  e.restitution = 0.6;
  return e;
}

sp::EmitterSettings smoke() {
  sp::EmitterSettings e;
  e.name = "smoke";
  e.position_m = {1.0, -1.0, 0.5};
  e.emitter_velocity_mps = {0.5, 0.0, 0.0};
  e.rate_per_s = 700;
  e.time_to_live_min_s = 1.0;
  e.time_to_live_max_s = 3.0;
  e.velocity.kind = sp::VelocityKind::kBox;
  e.velocity.mean_mps = {0.0, 0.5, 0.0};
  e.velocity.spread_mps = {0.3, 0.2, 0.3};
  e.acceleration_mps2 = {0.1, 0.4, 0.0};
  e.max_particles = 2000;
  return e;
}

class GpuParticlesLevels : public ::testing::TestWithParam<sp::ParticleLevel> {};

TEST_P(GpuParticlesLevels, AgreesWithCpuForTheSameSeed) {
  sp::ParticleSettings s;
  s.level = GetParam();
  s.room_size_m = 4.0;
  s.seed = 7;
  s.kernel = sp::Kernel::kAuto;
  sp::ParticleSystem cpu(s);
  GpuParticleSystem gpu(*platform(), s);
  for (const auto& e : {sparks(), smoke()}) {
    cpu.add_emitter(e);
    gpu.add_emitter(e);
  }
  for (int k = 0; k < 120; ++k) {
    cpu.step(1.0 / 60);
    gpu.step(1.0 / 60);
    ASSERT_EQ(gpu.count(), cpu.count()) << "step " << k;
  }
  EXPECT_EQ(gpu.counters().spawned, cpu.counters().spawned);
  EXPECT_EQ(gpu.counters().died, cpu.counters().died);
  EXPECT_EQ(gpu.counters().updated, cpu.counters().updated);
  EXPECT_GT(cpu.counters().died, 0u);
  double max_dp = 0, max_dv = 0;
  auto diff = [](float a, float b) { return std::fabs(static_cast<double>(a) - static_cast<double>(b)); };
  for (std::size_t k = 0; k < cpu.emitter_count(); ++k) {
    const sp::ParticlePool& c = cpu.pool(k);
    sp::ParticlePool g;
    gpu.read_back(k, &g);
    ASSERT_EQ(g.size(), c.size());
    EXPECT_FLOAT_EQ(g.size_m, c.size_m);
    EXPECT_EQ(g.max_particles, c.max_particles);
    std::map<std::uint32_t, std::size_t> by_id;
    for (std::size_t i = 0; i < g.size(); ++i) by_id[g.id[i]] = i;
    for (std::size_t i = 0; i < c.size(); ++i) {
      auto it = by_id.find(c.id[i]);
      ASSERT_NE(it, by_id.end()) << "particle " << c.id[i] << " missing on the GPU";
      const std::size_t j = it->second;
      max_dp = std::max({max_dp, diff(g.px[j], c.px[i]), diff(g.py[j], c.py[i]), diff(g.pz[j], c.pz[i])});
      max_dv = std::max({max_dv, diff(g.vx[j], c.vx[i]), diff(g.vy[j], c.vy[i]), diff(g.vz[j], c.vz[i])});
      EXPECT_FLOAT_EQ(g.age[j], c.age[i]);
      EXPECT_FLOAT_EQ(g.ttl[j], c.ttl[i]);
    }
  }
  EXPECT_LE(max_dp, kPositionTolerance);
  EXPECT_LE(max_dv, kVelocityTolerance);
  std::cout << "[ gpu particles ] level " << sp::to_string(GetParam()) << ": " << cpu.count()
            << " live, max |dp| " << max_dp << " m, max |dv| " << max_dv << " m/s\n";
}

INSTANTIATE_TEST_SUITE_P(Levels, GpuParticlesLevels,
                         ::testing::Values(sp::ParticleLevel::kLow, sp::ParticleLevel::kMedium,
                                           sp::ParticleLevel::kHigh, sp::ParticleLevel::kVeryHigh),
                         [](const auto& info) { return std::string(sp::to_string(info.param)); });

TEST(GpuParticles, LevelsReduceTheCountAsTheCpuDoes) {
  std::size_t very_high = 0;
  for (auto level : {sp::ParticleLevel::kVeryHigh, sp::ParticleLevel::kLow}) {
    sp::ParticleSettings s;
    s.level = level;
    GpuParticleSystem gpu(*platform(), s);
    sp::EmitterSettings e = smoke();
    e.rate_per_s = 0;
    e.burst = 8000;
    e.max_particles = 8000;
    gpu.add_emitter(e);
    gpu.step(0.01);
    if (level == sp::ParticleLevel::kVeryHigh) {
      very_high = gpu.count();
    } else {
      EXPECT_EQ(gpu.count() * 4, very_high);  // low = 75% fewer
      EXPECT_GT(gpu.pool_info(0).size_m, e.size_m);  // compensated
    }
  }
  EXPECT_EQ(very_high, 8000u);
}

TEST(GpuParticles, NoParticles) {
  sp::ParticleSettings s;
  GpuParticleSystem none(*platform(), s);
  none.step(0.1);
  EXPECT_EQ(none.count(), 0u);
  GpuParticleSystem empty(*platform(), s);
  sp::EmitterSettings e = smoke();
  e.max_particles = 0;
  empty.add_emitter(e);
  for (int k = 0; k < 5; ++k) empty.step(0.1);
  EXPECT_EQ(empty.count(), 0u);
  EXPECT_EQ(empty.counters().spawned, 0u);
  sp::ParticlePool out;
  empty.read_back(0, &out);
  EXPECT_EQ(out.size(), 0u);
}

TEST(GpuParticles, TimeToLiveZeroIsNeverSeenAlive) {
  sp::ParticleSettings s;
  GpuParticleSystem gpu(*platform(), s);
  sp::EmitterSettings e = smoke();
  e.time_to_live_min_s = e.time_to_live_max_s = 0.0;
  e.burst = 100;
  gpu.add_emitter(e);
  for (int k = 0; k < 3; ++k) {
    gpu.step(1.0 / 60);
    EXPECT_EQ(gpu.count(), 0u);
  }
  EXPECT_GT(gpu.counters().spawned, 100u);
  EXPECT_EQ(gpu.counters().died, gpu.counters().spawned);
}

TEST(GpuParticles, OneMillionParticlesStepAgainstTheClosedForm) {
  constexpr int kN = 1000000;
  sp::ParticleSettings s;
  s.record_spawns = false;
  GpuParticleSystem gpu(*platform(), s);
  sp::EmitterSettings e;
  e.rate_per_s = 0;
  e.burst = kN;
  e.max_particles = kN;
  e.time_to_live_min_s = e.time_to_live_max_s = 100.0;
  e.spawn_half_extents_m = {10, 10, 10};
  e.velocity.kind = sp::VelocityKind::kSphere;
  e.velocity.speed_min_mps = 1;
  e.velocity.speed_max_mps = 5;
  gpu.add_emitter(e);
  const double dt = 0.05;
  gpu.step(dt);
  ASSERT_EQ(gpu.count(), static_cast<std::size_t>(kN));
  EXPECT_EQ(gpu.capacity(), static_cast<std::size_t>(kN));
  // Replay the spawns (same seed, same order) and compare with the closed form.
  sim::SplitMix64 rng(sp::emitter_seed(s.seed, 0));
  std::vector<sp::SpawnSample> start(kN);
  for (auto& v : start) v = sp::sample_spawn(e, e.position_m, rng);
  sp::ParticlePool g;
  gpu.read_back(0, &g);
  double max_err = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const sp::SpawnSample& s0 = start[g.id[i]];
    const sim::Vec3 p = s0.position_m + s0.velocity_mps * dt + e.acceleration_mps2 * (0.5 * dt * dt);
    max_err = std::max({max_err, std::fabs(g.px[i] - p.x), std::fabs(g.py[i] - p.y), std::fabs(g.pz[i] - p.z)});
  }
  // Float state in a 20 m spawn box: spawn rounding (<= 6e-7 m) plus one step's rounding.
  EXPECT_LE(max_err, 5e-6);
}

TEST(GpuParticles, BadInputIsAClearError) {
  sp::ParticleSettings s;
  GpuParticleSystem gpu(*platform(), s);
  sp::EmitterSettings bad = smoke();
  bad.size_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(gpu.add_emitter(bad), std::invalid_argument);
  gpu.add_emitter(smoke());
  EXPECT_THROW(gpu.step(-1.0), std::invalid_argument);
  EXPECT_THROW(gpu.step(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  gpu.step(0.01);
  EXPECT_THROW(gpu.add_emitter(smoke()), std::logic_error);
  s.room_size_m = -1;
  EXPECT_THROW(GpuParticleSystem(*platform(), s), std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render::particles
