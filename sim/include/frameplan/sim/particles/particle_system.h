// A CPU particle system (thesis 4.3.6, claim PA): emitters spawn particles, the simulation
// moves them exactly under constant acceleration, particles die when their age reaches their
// time to live, and optionally bounce off the room's faces. (Rendering comes with GL.)
//
// Each emitter owns a pool of particles stored as structure of arrays (floats: position,
// velocity, age, time to live: 32 bytes per particle, plus a 4-byte id); its acceleration,
// size and alpha are per pool, so the update kernel streams the arrays with no gathers. Pools
// are updated in blocks of 4096 particles spread over OpenMP threads; dead particles are
// found block by block and removed by moving the last live particle into their slot
// (descending order, serial), so the result is the same for every thread count.
//
// A step of dt: spawn (age 0, emitter position at the step's start), update by dt, remove
// particles with age >= time to live. A particle with time to live 0 is never seen alive.
#ifndef FRAMEPLAN_SIM_PARTICLES_PARTICLE_SYSTEM_H_
#define FRAMEPLAN_SIM_PARTICLES_PARTICLE_SYSTEM_H_

#include <cstdint>
#include <vector>

#include "frameplan/sim/particles/settings.h"
#include "frameplan/sim/random.h"

namespace frameplan::sim::particles {

struct ParticlePool {
  EmitterSettings emitter;  // as given (very_high values)
  QualityScale scale;       // the level's factors
  double rate_per_s = 0.0;  // scaled
  int burst = 0;            // scaled
  std::size_t max_particles = 0;  // scaled
  float size_m = 0.0f;      // scaled
  float alpha = 0.0f;       // scaled
  std::vector<float> px, py, pz, vx, vy, vz, age, ttl;
  std::vector<std::uint32_t> id;
  std::size_t size() const { return px.size(); }
};

// Initial state of one particle, kept when ParticleSettings::record_spawns is set.
struct SpawnRecord {
  std::uint32_t emitter;
  std::uint32_t id;
  double time_s;  // birth time (start of the step that spawned it)
  Vec3 position_m;
  Vec3 velocity_mps;
  Vec3 acceleration_mps2;
  double ttl_s;
};

// The pool an emitter gets at `level` (scaled rate, burst, cap, size, alpha; no particles).
// Throws std::invalid_argument when emitter.validate() fails. Shared with the GPU path.
ParticlePool make_pool(ParticleLevel level, const EmitterSettings& emitter);

// One new particle's initial state drawn from `rng` (spawn region around `origin`, the
// emitter's velocity distribution, time to live): the CPU and GPU paths draw the same
// sequence, so the same seed gives the same particles on both.
struct SpawnSample {
  Vec3 position_m;
  Vec3 velocity_mps;
  double ttl_s;
};
SpawnSample sample_spawn(const EmitterSettings& emitter, const Vec3& origin, SplitMix64& rng);

// The RNG seed of emitter `index` (0-based) of a system seeded with `seed`.
std::uint64_t emitter_seed(std::uint64_t seed, std::size_t index);

struct ParticleCounters {
  std::uint64_t steps = 0;
  std::uint64_t spawned = 0;
  std::uint64_t updated = 0;  // particle updates (the work measure)
  std::uint64_t died = 0;
};

class ParticleSystem {
 public:
  // Throws std::invalid_argument when settings.validate() fails.
  explicit ParticleSystem(const ParticleSettings& settings);

  // Throws std::invalid_argument when emitter.validate() fails. Returns the emitter index.
  std::size_t add_emitter(const EmitterSettings& emitter);

  // Throws std::invalid_argument when dt_s is not finite and positive.
  void step(double dt_s);

  std::size_t count() const;  // live particles, all emitters
  std::size_t emitter_count() const { return pools_.size(); }
  const ParticlePool& pool(std::size_t emitter) const { return pools_.at(emitter); }
  const std::vector<SpawnRecord>& spawns() const { return spawns_; }
  const ParticleCounters& counters() const { return counters_; }
  const ParticleSettings& settings() const { return settings_; }
  double time_s() const { return time_; }

 private:
  void spawn(std::size_t emitter, double dt_s);
  void update(ParticlePool& pool, double dt_s, int threads);

  ParticleSettings settings_;
  std::vector<ParticlePool> pools_;
  std::vector<double> emission_carry_;
  std::vector<SplitMix64> rngs_;
  std::vector<SpawnRecord> spawns_;
  std::vector<std::vector<std::uint32_t>> dead_per_thread_;
  std::vector<std::uint32_t> dead_;
  ParticleCounters counters_;
  double time_ = 0.0;
  std::uint32_t next_id_ = 0;
  bool first_step_ = true;
};

}  // namespace frameplan::sim::particles

#endif  // FRAMEPLAN_SIM_PARTICLES_PARTICLE_SYSTEM_H_
