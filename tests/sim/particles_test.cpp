// Particle system (thesis PA, C11, T4.11): levels, closed form, kernels, edge cases.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/particles/update_kernels.h"

namespace frameplan::sim::particles {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const ParticleLevel kLevels[] = {ParticleLevel::kLow, ParticleLevel::kMedium, ParticleLevel::kHigh,
                                 ParticleLevel::kVeryHigh};

EmitterSettings fountain() {
  EmitterSettings e;
  e.position_m = {0, -40, 0};
  e.spawn_half_extents_m = {0.5, 0.1, 0.5};
  e.rate_per_s = 3000;
  e.time_to_live_min_s = 1.5;
  e.time_to_live_max_s = 2.5;
  e.velocity.mean_mps = {0, 12, 0};
  e.velocity.spread_mps = {3, 2, 3};
  e.size_m = 0.1;
  e.alpha = 0.5;
  e.max_particles = 9000;
  return e;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParticleLevel, CatalogIdsAndReductions) {
  EXPECT_EQ(reduction(ParticleLevel::kLow), 0.75);
  EXPECT_EQ(reduction(ParticleLevel::kMedium), 0.5);
  EXPECT_EQ(reduction(ParticleLevel::kHigh), 0.25);
  EXPECT_EQ(reduction(ParticleLevel::kVeryHigh), 0.0);
  for (ParticleLevel l : kLevels) EXPECT_EQ(parse_particle_level(to_string(l)), l);
  EXPECT_NE(error_of([] { parse_particle_level("ultra"); }).find("very_high"), std::string::npos);
}

// PA: count x (1 - r); size and alpha compensate so count x size^2 x alpha stays the same.
TEST(ParticleLevel, ReductionKeepsCoverage) {
  for (double alpha : {0.1, 0.5, 0.9}) {
    for (ParticleLevel l : kLevels) {
      const QualityScale q = quality_scale(l, alpha);
      EXPECT_DOUBLE_EQ(q.count, 1 - reduction(l));
      EXPECT_LE(alpha * q.alpha, 1.0);
      EXPECT_NEAR(q.count * q.size * q.size * q.alpha, 1.0, 1e-12) << to_string(l) << " alpha " << alpha;
    }
  }
}

TEST(ParticleSystem, LevelsScaleTheLiveCount) {
  std::size_t full = 0;
  for (ParticleLevel l : {ParticleLevel::kVeryHigh, ParticleLevel::kHigh, ParticleLevel::kMedium, ParticleLevel::kLow}) {
    ParticleSettings s;
    s.level = l;
    ParticleSystem sys(s);
    sys.add_emitter(fountain());
    for (int k = 0; k < 60; ++k) sys.step(1.0 / 60);  // 1 s, no particle has died yet
    if (l == ParticleLevel::kVeryHigh) full = sys.count();
    EXPECT_NEAR(static_cast<double>(sys.count()), (1 - reduction(l)) * 3000.0, 1.0) << to_string(l);
  }
  EXPECT_EQ(full, 3000u);  // rate 3000/s for 1 s, exactly (fractional carry)
}

// V' = V + a t and P' = P + V t + a t^2 / 2 are exact for constant acceleration: after 2 s
// (120 steps) every particle matches its closed form to float rounding, bound 1e-3 m.
TEST(ParticleSystem, MatchesTheClosedForm) {
  for (Kernel k : {Kernel::kScalar, Kernel::kAuto}) {
    ParticleSettings s;
    s.kernel = k;
    s.record_spawns = true;
    ParticleSystem sys(s);
    sys.add_emitter(fountain());
    for (int i = 0; i < 120; ++i) sys.step(1.0 / 60);
    const ParticlePool& p = sys.pool(0);
    ASSERT_GT(p.size(), 1000u);
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const SpawnRecord& r = sys.spawns().at(p.id[i]);
      ASSERT_EQ(r.id, p.id[i]);
      const double t = sys.time_s() - r.time_s;
      const Vec3 exact = r.position_m + r.velocity_mps * t + r.acceleration_mps2 * (0.5 * t * t);
      worst = std::max(worst, length(exact - Vec3{p.px[i], p.py[i], p.pz[i]}));
      EXPECT_LT(p.age[i], p.ttl[i]);
    }
    EXPECT_LT(worst, 1e-3);
  }
}

TEST(UpdateKernels, Avx2AgreesWithScalar) {
  if (!avx2_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  const std::size_t n = 1003;  // not a multiple of 8: the tail path runs too
  std::vector<float> a[7], b[7];
  for (int k = 0; k < 7; ++k) {
    a[k].resize(n);
    for (std::size_t i = 0; i < n; ++i) a[k][i] = static_cast<float>(std::sin(0.1 * i + k) * 10);
    b[k] = a[k];
  }
  auto span = [n](std::vector<float>* v) {
    return ParticleSpan{v[0].data(), v[1].data(), v[2].data(), v[3].data(), v[4].data(), v[5].data(), v[6].data(), n};
  };
  const Motion m{0.5f, -9.81f, 0.25f, 1.0f / 60};
  for (int step = 0; step < 100; ++step) {
    update_scalar(span(a), m);
    update_avx2(span(b), m);
  }
  for (int k = 0; k < 7; ++k)
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(a[k][i], b[k][i], 1e-4f * (1 + std::fabs(a[k][i])));
}

TEST(ParticleSystem, ZeroParticles) {
  ParticleSystem none{ParticleSettings{}};
  for (int k = 0; k < 10; ++k) none.step(1.0 / 60);
  EXPECT_EQ(none.count(), 0u);
  EmitterSettings idle = fountain();
  idle.rate_per_s = 0;
  idle.burst = 0;
  ParticleSystem sys{ParticleSettings{}};
  sys.add_emitter(idle);
  for (int k = 0; k < 10; ++k) sys.step(1.0 / 60);
  EXPECT_EQ(sys.count(), 0u);
  EXPECT_EQ(sys.counters().updated, 0u);
  EmitterSettings capped = fountain();
  capped.max_particles = 0;
  sys.add_emitter(capped);
  sys.step(1.0 / 60);
  EXPECT_EQ(sys.count(), 0u);
}

TEST(ParticleSystem, TimeToLiveZeroIsNeverSeenAlive) {
  EmitterSettings e = fountain();
  e.time_to_live_min_s = e.time_to_live_max_s = 0;
  e.burst = 500;
  ParticleSystem sys{ParticleSettings{}};
  sys.add_emitter(e);
  for (int k = 0; k < 30; ++k) {
    sys.step(1.0 / 60);
    EXPECT_EQ(sys.count(), 0u);
  }
  EXPECT_EQ(sys.counters().spawned, sys.counters().died);
  EXPECT_GT(sys.counters().spawned, 500u);
}

TEST(ParticleSystem, DeterministicAcrossRunsAndThreadCounts) {
  auto run = [](int threads) {
    ParticleSettings s;
    s.threads = threads;
    s.seed = 9;
    ParticleSystem sys(s);
    EmitterSettings e = fountain();
    e.rate_per_s = 60000;
    e.max_particles = 100000;
    e.collide_with_room = true;
    sys.add_emitter(e);
    for (int k = 0; k < 150; ++k) sys.step(1.0 / 60);
    const ParticlePool& p = sys.pool(0);
    return std::make_pair(p.id, p.py);
  };
  const auto a = run(1), b = run(1), c = run(2);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_GT(a.first.size(), 50000u);
}

TEST(ParticleSystem, RoomCollisionKeepsParticlesInside) {
  ParticleSettings s;
  s.room_size_m = 10;
  ParticleSystem sys(s);
  EmitterSettings e = fountain();
  e.position_m = {0, 0, 0};
  e.velocity.kind = VelocityKind::kSphere;
  e.velocity.speed_min_mps = 20;
  e.velocity.speed_max_mps = 40;
  e.time_to_live_min_s = e.time_to_live_max_s = 5;
  e.collide_with_room = true;
  sys.add_emitter(e);
  for (int k = 0; k < 120; ++k) sys.step(1.0 / 60);
  const ParticlePool& p = sys.pool(0);
  const float lim = 5.0f - 0.5f * p.size_m + 1e-4f;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE(std::fabs(p.px[i]), lim);
    ASSERT_LE(std::fabs(p.py[i]), lim);
    ASSERT_LE(std::fabs(p.pz[i]), lim);
  }
}

// Scale: one million particles must run.
TEST(ParticleSystem, OneMillionParticlesRun) {
  EmitterSettings e = fountain();
  e.rate_per_s = 0;
  e.burst = 1000000;
  e.max_particles = 1000000;
  e.time_to_live_min_s = e.time_to_live_max_s = 10;
  ParticleSystem sys{ParticleSettings{}};
  sys.add_emitter(e);
  for (int k = 0; k < 3; ++k) sys.step(1.0 / 60);
  EXPECT_EQ(sys.count(), 1000000u);
  const ParticlePool& p = sys.pool(0);
  for (std::size_t i = 0; i < p.size(); i += 997) ASSERT_TRUE(std::isfinite(p.py[i]));
}

TEST(ParticleSystem, NaNAndNegativeParametersRejectedWithTheirNames) {
  ParticleSystem sys{ParticleSettings{}};
  EmitterSettings e = fountain();
  e.rate_per_s = kNaN;
  e.time_to_live_min_s = -1;
  e.size_m = 0;
  e.velocity.spread_mps.x = -2;
  const std::string msg = error_of([&] { sys.add_emitter(e); });
  EXPECT_NE(msg.find("rate_per_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("time_to_live_min_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("size_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("velocity.spread_mps"), std::string::npos) << msg;
  EXPECT_EQ(sys.emitter_count(), 0u);
  EXPECT_NE(error_of([&] { sys.step(kNaN); }).find("dt must be finite and positive"), std::string::npos);
  EXPECT_NE(error_of([&] { sys.step(-1); }).find("dt must be finite and positive"), std::string::npos);
  ParticleSettings bad;
  bad.room_size_m = -5;
  EXPECT_NE(error_of([&] { ParticleSystem x(bad); }).find("room_size_m"), std::string::npos);
}

}  // namespace
}  // namespace frameplan::sim::particles
