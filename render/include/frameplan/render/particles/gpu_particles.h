// GPU particles (thesis 4.3.6, claims PA, C11): the CPU particle system's
// simulation (sim/particles/particle_system.h) as a GLSL 4.30 compute shader.
//
// The same levels, emitters and results: pools are made by sim::particles::make_pool (the
// level's count reduction with size and alpha compensation, particles/settings.h) and
// particles are spawned on the CPU by sim::particles::sample_spawn from the same seeds in the
// same order, so for one seed the GPU and CPU systems hold the same particles (same ids).
// One compute invocation updates one particle exactly for constant acceleration
// (V' = V + a t, P' = P + V t + a t^2 / 2 with the CPU's float constants and a fused
// multiply-add, as the AVX2 kernel), ages it, reflects it off the room's faces like
// sim::particles::collide_room, and, when it is still alive (age < time to live), appends it
// to the other of two buffers with an atomic counter (stream compaction). The order of
// particles inside a pool's range is therefore unspecified; ids identify them.
//
// Storage is allocated once, at the first step, for the sum of the pools' particle caps:
// two particle buffers (ping-pong) of 32 bytes per particle (std430 struct { vec4
// position_age; vec4 velocity_ttl; }), two id buffers of 4 bytes, one live counter per
// pool. Emitters must be added before the first step. Each step reads the live counters
// back (one small synchronous read: the next spawn needs them), so a step's wall time
// includes the GPU's work.
//
// Bytes per particle update: 32 read + 32 written + 4 + 4 (id) = 72.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "frameplan/sim/particles/particle_system.h"
#include "frameplan/sim/particles/settings.h"

namespace frameplan::render {
class Platform;
}

namespace frameplan::render::particles {

inline constexpr double kGpuBytesPerUpdate = 72.0;

class GpuParticleSystem {
 public:
  // The platform's context must be current whenever this object is used. Throws
  // std::invalid_argument when settings.validate() fails (settings.threads and
  // settings.kernel are CPU-only and ignored).
  GpuParticleSystem(Platform& platform, const sim::particles::ParticleSettings& settings);
  ~GpuParticleSystem();
  GpuParticleSystem(const GpuParticleSystem&) = delete;
  GpuParticleSystem& operator=(const GpuParticleSystem&) = delete;

  // Throws std::invalid_argument when emitter.validate() fails and std::logic_error after
  // the first step (storage is fixed then). Returns the emitter index.
  std::size_t add_emitter(const sim::particles::EmitterSettings& emitter);

  // Throws std::invalid_argument when dt_s is not finite and positive.
  void step(double dt_s);

  std::size_t count() const;                     // live particles, all emitters
  std::size_t count(std::size_t emitter) const;  // live particles of one emitter
  std::size_t emitter_count() const;
  // The pool's scaled values (rate, cap, size, alpha); its arrays stay empty.
  const sim::particles::ParticlePool& pool_info(std::size_t emitter) const;
  // Copies the emitter's live particles into `out`'s arrays (px .. ttl, id), GPU order.
  void read_back(std::size_t emitter, sim::particles::ParticlePool* out) const;
  const sim::particles::ParticleCounters& counters() const;
  double time_s() const;

  // For the particle renderer: the GL name of the buffer holding the live particles (layout
  // above; 0 before the first step) and the first slot of an emitter's range.
  unsigned int particle_buffer() const;
  std::size_t first_slot(std::size_t emitter) const;
  std::size_t capacity() const;  // particle slots (0 before the first step)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render::particles
