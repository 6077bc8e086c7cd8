#include "frameplan/sim/particles/particle_system.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "frameplan/sim/particles/update_kernels.h"
#include "../threads.h"

namespace frameplan::sim::particles {
namespace {

constexpr std::size_t kBlock = 4096;

}  // namespace

ParticleSystem::ParticleSystem(const ParticleSettings& settings) : settings_(settings) { settings.check(); }

ParticlePool make_pool(ParticleLevel level, const EmitterSettings& e) {
  const std::string problems = e.validate();
  if (!problems.empty()) throw std::invalid_argument("particle emitter '" + e.name + "': " + problems);
  ParticlePool pool;
  pool.emitter = e;
  pool.scale = quality_scale(level, e.alpha);
  pool.rate_per_s = e.rate_per_s * pool.scale.count;
  pool.burst = static_cast<int>(std::lround(e.burst * pool.scale.count));
  if (e.burst > 0) pool.burst = std::max(pool.burst, 1);
  pool.max_particles = static_cast<std::size_t>(std::llround(e.max_particles * pool.scale.count));
  if (e.max_particles > 0) pool.max_particles = std::max<std::size_t>(pool.max_particles, 1);
  pool.size_m = static_cast<float>(e.size_m * pool.scale.size);
  pool.alpha = static_cast<float>(e.alpha * pool.scale.alpha);
  return pool;
}

SpawnSample sample_spawn(const EmitterSettings& e, const Vec3& origin, SplitMix64& rng) {
  const Vec3& h = e.spawn_half_extents_m;
  const Vec3 pos = origin + Vec3{rng.uniform(-h.x, h.x), rng.uniform(-h.y, h.y), rng.uniform(-h.z, h.z)};
  Vec3 vel = e.velocity.mean_mps;
  if (e.velocity.kind == VelocityKind::kBox) {
    const Vec3& s = e.velocity.spread_mps;
    vel += Vec3{rng.uniform(-s.x, s.x), rng.uniform(-s.y, s.y), rng.uniform(-s.z, s.z)};
  } else {
    // Uniform direction on the sphere (Archimedes: z uniform, azimuth uniform).
    const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, 6.283185307179586);
    const double rxy = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double speed = rng.uniform(e.velocity.speed_min_mps, e.velocity.speed_max_mps);
    vel += Vec3{rxy * std::cos(phi), rxy * std::sin(phi), z} * speed;
  }
  const double ttl = rng.uniform(e.time_to_live_min_s, e.time_to_live_max_s);
  return {pos, vel, ttl};
}

std::uint64_t emitter_seed(std::uint64_t seed, std::size_t index) {
  return seed * 0x100000001B3ull + index + 1;
}

std::size_t ParticleSystem::add_emitter(const EmitterSettings& e) {
  pools_.push_back(make_pool(settings_.level, e));
  emission_carry_.push_back(0.0);
  rngs_.emplace_back(emitter_seed(settings_.seed, pools_.size() - 1));
  return pools_.size() - 1;
}

void ParticleSystem::spawn(std::size_t k, double dt) {
  ParticlePool& p = pools_[k];
  const EmitterSettings& e = p.emitter;
  emission_carry_[k] += p.rate_per_s * dt;
  auto wanted = static_cast<std::size_t>(std::floor(emission_carry_[k]));
  emission_carry_[k] -= static_cast<double>(wanted);
  if (first_step_) wanted += static_cast<std::size_t>(p.burst);
  const std::size_t room = p.max_particles > p.size() ? p.max_particles - p.size() : 0;
  const std::size_t n = std::min(wanted, room);
  if (n == 0) return;
  SplitMix64& rng = rngs_[k];
  const Vec3 origin = e.position_m + e.emitter_velocity_mps * time_;
  const std::size_t old = p.size();
  for (auto* a : {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz, &p.age, &p.ttl}) a->resize(old + n);
  p.id.resize(old + n);
  for (std::size_t i = old; i < old + n; ++i) {
    const SpawnSample sample = sample_spawn(e, origin, rng);
    const Vec3& pos = sample.position_m;
    const Vec3& vel = sample.velocity_mps;
    const double ttl = sample.ttl_s;
    p.px[i] = static_cast<float>(pos.x); p.py[i] = static_cast<float>(pos.y); p.pz[i] = static_cast<float>(pos.z);
    p.vx[i] = static_cast<float>(vel.x); p.vy[i] = static_cast<float>(vel.y); p.vz[i] = static_cast<float>(vel.z);
    p.age[i] = 0.0f;
    p.ttl[i] = static_cast<float>(ttl);
    p.id[i] = next_id_++;
    if (settings_.record_spawns) {
      // The recorded state is the float state the particle starts from.
      spawns_.push_back({static_cast<std::uint32_t>(k), p.id[i], time_,
                         {p.px[i], p.py[i], p.pz[i]}, {p.vx[i], p.vy[i], p.vz[i]}, e.acceleration_mps2, ttl});
    }
  }
  counters_.spawned += n;
}

void ParticleSystem::update(ParticlePool& p, double dt, int nt) {
  const std::size_t n = p.size();
  if (n == 0) return;
  const Motion m{static_cast<float>(p.emitter.acceleration_mps2.x), static_cast<float>(p.emitter.acceleration_mps2.y),
                 static_cast<float>(p.emitter.acceleration_mps2.z), static_cast<float>(dt)};
  const bool avx2 = settings_.kernel == Kernel::kAvx2 ||
                    (settings_.kernel == Kernel::kAuto && avx2_available());
  if (settings_.kernel == Kernel::kAvx2 && !avx2_available()) {
    throw std::invalid_argument("particle settings: kernel avx2 requested but this CPU lacks AVX2/FMA");
  }
  // Below a few blocks, waking threads costs more than it saves (and on a loaded machine a
  // sleeping thread can take milliseconds to wake).
  if (n < 4 * kBlock) nt = 1;
  const auto blocks = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
  dead_per_thread_.resize(static_cast<std::size_t>(nt));
  const float half = static_cast<float>(0.5 * settings_.room_size_m);
  const float radius = 0.5f * p.size_m;
  const float restitution = static_cast<float>(p.emitter.restitution);
  const bool collide = p.emitter.collide_with_room;
#pragma omp parallel num_threads(nt)
  {
#ifdef _OPENMP
    auto& dead = dead_per_thread_[static_cast<std::size_t>(omp_get_thread_num())];
#else
    auto& dead = dead_per_thread_[0];
#endif
    dead.clear();
#pragma omp for schedule(static)
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::size_t begin = static_cast<std::size_t>(b) * kBlock;
      const std::size_t count = std::min(kBlock, n - begin);
      const ParticleSpan span{p.px.data() + begin, p.py.data() + begin, p.pz.data() + begin,
                              p.vx.data() + begin, p.vy.data() + begin, p.vz.data() + begin,
                              p.age.data() + begin, count};
      if (avx2) {
        update_avx2(span, m);
      } else {
        update_scalar(span, m);
      }
      if (collide) collide_room(span, half, radius, restitution);
      for (std::size_t i = begin; i < begin + count; ++i) {
        if (p.age[i] >= p.ttl[i]) dead.push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
  dead_.clear();
  for (const auto& d : dead_per_thread_) dead_.insert(dead_.end(), d.begin(), d.end());
  counters_.updated += n;
  counters_.died += dead_.size();
  // Remove in descending order: move the last particle into each hole.
  std::size_t last = n;
  for (auto it = dead_.rbegin(); it != dead_.rend(); ++it) {
    const std::size_t d = *it;
    --last;
    if (d != last) {
      for (auto* a : {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz, &p.age, &p.ttl}) (*a)[d] = (*a)[last];
      p.id[d] = p.id[last];
    }
  }
  for (auto* a : {&p.px, &p.py, &p.pz, &p.vx, &p.vy, &p.vz, &p.age, &p.ttl}) a->resize(last);
  p.id.resize(last);
}

void ParticleSystem::step(double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("particle step: dt must be finite and positive, got " + std::to_string(dt_s));
  }
  const int nt = thread_count(settings_.threads);
  for (std::size_t k = 0; k < pools_.size(); ++k) spawn(k, dt_s);
  first_step_ = false;
  for (ParticlePool& p : pools_) update(p, dt_s, nt);
  time_ += dt_s;
  ++counters_.steps;
}

std::size_t ParticleSystem::count() const {
  std::size_t n = 0;
  for (const ParticlePool& p : pools_) n += p.size();
  return n;
}

}  // namespace frameplan::sim::particles
