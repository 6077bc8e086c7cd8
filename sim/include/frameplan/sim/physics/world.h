// A rigid-body world: spheres and oriented boxes in the cubic room (thesis 4.3.5, claim PH).
//
// Each step at a Newtonian level (settings.h) runs `substeps` sub-steps of
//   1. bounding boxes (expanded by the distance a body can travel in the sub-step when the
//      level is continuous) and the uniform-grid broad phase (broad_phase.h);
//   2. narrow phase (collision.h) against other bodies and the room's six faces;
//   3. contact preparation: effective masses, restitution and static/kinetic friction chosen
//      from the velocities before forces act, warm start from the previous sub-step's impulses;
//   4. forces: v += (g + F/m) h, w += I^-1 tau h (structure of arrays, vectorised);
//   5. sequential impulses per island (islands in parallel with OpenMP, each island in a fixed
//      order): Coulomb friction (disc), non-penetration, and split-impulse pseudo-velocities
//      that remove penetration without adding kinetic energy. The second half of the
//      iterations are shock-propagation sweeps: contacts in order of height, the lower body of
//      a supporting contact treated as immovable, which is what keeps a 1:10000 mass-ratio
//      stack standing (plain PGS converges by a factor M / (M + m) per iteration there).
//      Their one-sided impulses are accumulated apart and warm started on the upper body
//      alone, so the upper body's support converges over the steps as a box on the floor
//      does (even at low, with 2 shock sweeps); the lower body, and the floor under it, feel
//      only the two-sided part of that support. Restitution follows Poisson's
//      hypothesis: after the iterations, each bouncing contact gets e times its compression
//      impulse, which conserves kinetic energy for e = 1 even when contacts collide together;
//   6. positions and orientations from the new velocities (symplectic Euler).
//
// Continuous collision (high, very_high) uses speculative contacts: a pair closer than the
// distance it can close in one sub-step gets a contact that only allows it to close the gap,
// so a body cannot pass through a thin wall at any speed. A bounce predicted within a sub-step
// is applied at its start; for single-point contacts a pseudo-velocity of (1 + e) sep / h
// towards the contact then puts the body where the exact time-of-impact bounce would, while
// face manifolds may turn around up to one sub-step's travel early.
//
// State is kept as structure of arrays (double precision, 8 bytes per component); the solver
// gathers the bodies it touches into a compact array (80 bytes of velocity and mass data per
// body) for locality, as Box2D's b2BodyState does. Gyroscopic torque is not modelled.
//
// Threads (settings.threads): a sub-step has five phases that can run in parallel (forces and
// bounds, broad phase, narrow phase, solver over chunks of islands, integration). A phase is
// split only when every thread gets enough work to outweigh a fork/join many times over
// (world.cpp), so small worlds (the 1000-sphere benchmark scene included) run
// exactly as on one thread; WorkCounters::parallel_regions counts the phases that had the
// work. With settings.adapt_threads, a thread tuner runs 2 of every 32 such steps in the other
// mode (one thread, or all) and switches when that was more than 10% faster: on cores shared
// with other processes a late thread holds up every join, and one thread is then faster.
// Results are deterministic for a given scene and time step, and do not depend on the thread
// count or the tuner: work is handed out in fixed chunks whose outputs are joined in chunk
// order, and islands share no body.
#ifndef FRAMEPLAN_SIM_PHYSICS_WORLD_H_
#define FRAMEPLAN_SIM_PHYSICS_WORLD_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "frameplan/sim/math.h"
#include "frameplan/sim/physics/body.h"
#include "frameplan/sim/physics/settings.h"

namespace frameplan::sim::physics {

// Work done, summed over steps until reset.
struct WorkCounters {
  std::uint64_t steps = 0;
  std::uint64_t substeps = 0;
  std::uint64_t body_updates = 0;     // bodies integrated (summed over sub-steps)
  std::uint64_t broad_tests = 0;      // candidate pairs tested in the broad phase
  std::uint64_t narrow_tests = 0;     // shape pairs (and body-wall pairs) given to the narrow phase
  std::uint64_t contacts = 0;         // contact points generated (summed over sub-steps)
  std::uint64_t contact_solves = 0;   // contact point x solver sweeps: the "calculations" of settings.h
  std::uint64_t parallel_regions = 0; // phases with work for more than one thread (one fork/join each)
  std::uint64_t serial_steps = 0;     // steps with such phases that the thread tuner ran on 1 thread
};

class World {
 public:
  // Throws std::invalid_argument when settings.validate() fails.
  explicit World(const PhysicsSettings& settings);
  World(const World&);
  World& operator=(const World&);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  // Throws std::invalid_argument when desc.validate() fails or the body lies outside the room.
  BodyId add_body(const BodyDesc& desc);

  // Force through the centre of mass and torque, applied during the next step only.
  void apply_force(BodyId id, const Vec3& force_n);
  void apply_torque(BodyId id, const Vec3& torque_nm);

  // Advances by dt_s. Throws std::invalid_argument when dt_s is not finite and positive.
  void step(double dt_s);

  std::size_t body_count() const;
  Vec3 position(BodyId id) const;
  Quat orientation(BodyId id) const;
  Vec3 velocity(BodyId id) const;
  Vec3 angular_velocity(BodyId id) const;
  double mass(BodyId id) const;  // 0 for static bodies
  void set_velocity(BodyId id, const Vec3& velocity_mps);

  // Sum of 1/2 m v^2 + 1/2 w.I.w over dynamic bodies.
  double kinetic_energy_j() const;
  // Contact points in the last sub-step.
  std::size_t contact_count() const;
  // Deepest penetration among the last sub-step's contacts (0 if none penetrate).
  double max_penetration_m() const;

  double time_s() const;
  const PhysicsSettings& settings() const;
  const WorkCounters& counters() const;
  void reset_counters();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_WORLD_H_
