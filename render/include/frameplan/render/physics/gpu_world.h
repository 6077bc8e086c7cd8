// GPU rigid-body physics (issue 5; thesis 4.3.5, claims PH, C10): spheres in the cubic room
// as GLSL 4.30 compute shaders, at the levels of sim/physics/settings.h.
//
// What the GPU path supports, against the CPU World (sim/physics/world.h):
//   shapes      spheres only (static spheres with mass 0 included); boxes are rejected
//               (std::invalid_argument). The room's six faces are walls as on the CPU.
//   state       float (the CPU keeps doubles), positions, velocities, angular velocities;
//               orientation is not tracked (a sphere looks the same), no applied forces.
//   broad phase uniform grid of cell edge 4 r_max + 2 slop, hashed into a power-of-two table
//               (>= 2 N buckets): counts by atomic add, one work-group prefix sum, scatter,
//               then each bucket sorted by body index, so everything after is deterministic.
//   narrow      sphere-sphere and sphere-wall (faces of the room); contacts per body capped at
//               kGpuMaxContactsPerBody (overflow counted, overflowed_contacts()).
//   solver      Jacobi with mass splitting (each body's mass divided among its contacts, so
//               simultaneous impulses cannot overshoot), Coulomb friction (static below
//               static_friction_speed_mps, kinetic above), Newton restitution above
//               bounce_threshold_mps, Baumgarte position correction (position_correction of
//               the penetration beyond linear_slop_m per sub-step), no warm starting and no
//               shock propagation (so the 1:10000 mass-ratio stack is a CPU-only case).
//   continuous  speculative contacts at high and very_high, as on the CPU, but a body's
//               look-ahead against other bodies is capped at r_max per sub-step by the grid
//               (walls: uncapped), so bodies faster than r_max / h can pass through each other.
//   levels      sub-steps x iterations exactly as plan_for(level): very_high 2 x 8, high 1 x 12,
//               low 1 x 4 (discrete), off: the kinematic rules of settings.h, applied to each
//               body from the pre-rule state of its neighbours (Jacobi order; the CPU applies
//               pairs one after another).
// Deterministic: the same scene and time step give the same bits (no atomics decide an order).
// Every step ends with the GPU's work queued; readers (positions(), ...) wait for it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "frameplan/sim/math.h"
#include "frameplan/sim/physics/body.h"
#include "frameplan/sim/physics/settings.h"

namespace frameplan::render {
class Platform;
}

namespace frameplan::render::physics {

inline constexpr int kGpuMaxContactsPerBody = 24;

struct GpuWorkCounters {
  std::uint64_t steps = 0;
  std::uint64_t substeps = 0;
  std::uint64_t body_updates = 0;  // bodies integrated, summed over sub-steps
  std::uint64_t dispatches = 0;    // compute dispatches issued
};

class GpuWorld {
 public:
  // The platform's context must be current whenever this object is used. Throws
  // std::invalid_argument when the settings or a body are invalid, a body is not a sphere or
  // lies outside the room.
  GpuWorld(Platform& platform, const sim::physics::PhysicsSettings& settings,
           const std::vector<sim::physics::BodyDesc>& bodies);
  ~GpuWorld();
  GpuWorld(const GpuWorld&) = delete;
  GpuWorld& operator=(const GpuWorld&) = delete;

  // Throws std::invalid_argument when dt_s is not finite and positive.
  void step(double dt_s);

  // Waits until the GPU has done every queued step (benchmarks time step() + finish()).
  void finish() const;

  std::size_t body_count() const;
  std::vector<sim::Vec3> positions() const;
  std::vector<sim::Vec3> velocities() const;
  std::vector<sim::Vec3> angular_velocities() const;
  // Sum of 1/2 m v^2 + 1/2 I w^2 over dynamic bodies.
  double kinetic_energy_j() const;
  // Contact points (one per body per touching neighbour or wall) in the last sub-step, and
  // how many were dropped because a body had more than kGpuMaxContactsPerBody.
  std::size_t contact_count() const;
  std::size_t overflowed_contacts() const;

  double time_s() const;
  const sim::physics::PhysicsSettings& settings() const;
  const GpuWorkCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render::physics
