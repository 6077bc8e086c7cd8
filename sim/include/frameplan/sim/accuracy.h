// What accuracy costs in time (issue 5): for each quality level, an error against a reference
// and the wall time per step. `frameplan accuracy --subsystem physics|particles` prints these
// rows.
//
// Physics: the sphere-room scene (physics/scenes.h) run for `duration_s` at each level with
// time step dt, against very_high at dt/16. error = RMS position difference over bodies (m);
// velocity_error = RMS velocity difference (m/s). Colliding spheres are chaotic, so keep the
// duration short (default 1 s): the error then measures integration and contact error, not
// divergence of trajectories.
//
// Particles: an emitter run at each level; position_error and velocity_error are the largest
// deviation of any live particle from its closed form P0 + V0 t + a t^2 / 2 (float rounding:
// the update is exact). error = coverage error, the L1 difference between the level's
// coverage field (size^2 x alpha per particle, binned on an 8^3 grid) and the closed-form
// field of an independent very_high draw (another seed), over the latter's total: what the
// count reduction costs. The very_high row is the measure's sampling-noise floor.
#ifndef FRAMEPLAN_SIM_ACCURACY_H_
#define FRAMEPLAN_SIM_ACCURACY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "frameplan/sim/particles/settings.h"
#include "frameplan/sim/physics/scenes.h"

namespace frameplan::sim {

struct AccuracyRow {
  std::string level;          // catalog id
  double error = 0.0;         // the headline error, see error_measure
  double position_error_m = 0.0;
  double velocity_error_mps = 0.0;
  double time_per_step_s = 0.0;
  std::uint64_t steps = 0;
  std::string error_measure;
};

struct PhysicsAccuracyOptions {
  physics::SphereRoomScene scene{};
  double dt_s = 1.0 / 60.0;
  double duration_s = 1.0;
  int threads = 0;
  void check() const;  // throws std::invalid_argument
};

struct ParticleAccuracyOptions {
  particles::EmitterSettings emitter{};  // default: a 6000-particle fountain, see accuracy.cpp
  bool use_default_emitter = true;
  double dt_s = 1.0 / 60.0;
  double duration_s = 2.0;
  int threads = 0;
  std::uint64_t seed = 1;
  void check() const;  // throws std::invalid_argument
};

// The default emitter of ParticleAccuracyOptions (a 6000-particle fountain); the GPU rows
// (render/gpu_accuracy.h) use it too.
particles::EmitterSettings default_accuracy_fountain();

// Rows for off, low, high, very_high.
std::vector<AccuracyRow> physics_accuracy(const PhysicsAccuracyOptions& options);
// Rows for low, medium, high, very_high.
std::vector<AccuracyRow> particles_accuracy(const ParticleAccuracyOptions& options);

}  // namespace frameplan::sim

#endif  // FRAMEPLAN_SIM_ACCURACY_H_
