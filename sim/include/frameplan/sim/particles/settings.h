// Particle quality levels (thesis 4.3.6, Table 4.10, claim PA) and emitter settings.
//
// Levels are reductions in effect quality: low 75%, medium 50%, high 25%, very_high 0%.
// Here a reduction r scales what the effect costs and keeps what it looks like:
//   count    x (1 - r)       emission rate, burst and particle cap of every emitter;
//   alpha    x (1 - r)^-1/2  clamped to 1;
//   size     x whatever keeps count x size^2 x alpha (projected coverage) unchanged,
//            i.e. (1 - r)^-1/4 while alpha is not clamped.
// Work per step is proportional to the live count, so low does 25% of very_high's particle
// updates. The update itself is exact for constant acceleration at every level
// (V' = V + a t; P' = P + V t + a t^2 / 2), so the price of a lower level is sampling: fewer,
// larger particles, measured as coverage error (accuracy.h).
#ifndef FRAMEPLAN_SIM_PARTICLES_SETTINGS_H_
#define FRAMEPLAN_SIM_PARTICLES_SETTINGS_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "frameplan/sim/math.h"

namespace frameplan::sim::particles {

enum class ParticleLevel { kLow, kMedium, kHigh, kVeryHigh };

// Catalog ids: "low", "medium", "high", "very_high".
std::string_view to_string(ParticleLevel level);
// Throws std::invalid_argument naming the accepted ids.
ParticleLevel parse_particle_level(std::string_view id);

// Reduction in effect quality: 0.75, 0.5, 0.25, 0.
double reduction(ParticleLevel level);

struct QualityScale {
  double count = 1.0;
  double size = 1.0;
  double alpha = 1.0;
};
// The factors above for an emitter of base alpha `alpha`.
QualityScale quality_scale(ParticleLevel level, double alpha);

enum class VelocityKind { kBox, kSphere };

// Initial velocity: kBox = mean + uniform in [-spread, +spread] per component;
// kSphere = mean + a uniformly random direction times a speed uniform in [speed_min, speed_max].
struct VelocityDistribution {
  VelocityKind kind = VelocityKind::kBox;
  Vec3 mean_mps{};
  Vec3 spread_mps{1.0, 1.0, 1.0};
  double speed_min_mps = 0.0;
  double speed_max_mps = 1.0;
};

struct EmitterSettings {
  std::string name = "emitter";
  Vec3 position_m{};
  Vec3 emitter_velocity_mps{};       // the emitter moves (tread marks, trails)
  Vec3 spawn_half_extents_m{};       // spawn region: a box around the emitter
  double rate_per_s = 100.0;         // continuous emission
  int burst = 0;                     // particles emitted at once in the first step
  double time_to_live_min_s = 1.0;
  double time_to_live_max_s = 1.0;
  VelocityDistribution velocity{};
  Vec3 acceleration_mps2{0.0, -9.81, 0.0};
  double size_m = 0.1;
  double alpha = 1.0;
  float color[3] = {1.0f, 1.0f, 1.0f};
  int max_particles = 10000;         // at very_high; scaled by the level
  bool collide_with_room = false;
  double restitution = 0.5;

  // Empty when valid; otherwise every problem, one per line.
  std::string validate() const;
};

enum class Kernel { kAuto, kScalar, kAvx2 };

struct ParticleSettings {
  ParticleLevel level = ParticleLevel::kVeryHigh;
  double room_size_m = 100.0;
  int threads = 0;            // OpenMP threads; 0 = the OpenMP default (pools under 16384 particles use 1)
  Kernel kernel = Kernel::kAuto;
  std::uint64_t seed = 1;
  bool record_spawns = false; // keep every particle's initial state (accuracy checks)

  std::string validate() const;
  // Throws std::invalid_argument with validate()'s text.
  void check() const;
};

// The measured sweeps' emitter (measure/sim_harness.h) and `run`'s: one burst of `count`
// particles at the room's centre that live for ever, flying out at 1-5 m/s in every
// direction and bouncing off the room: a steady `count` alive.
EmitterSettings steady_emitter(int count);

}  // namespace frameplan::sim::particles

#endif  // FRAMEPLAN_SIM_PARTICLES_SETTINGS_H_
