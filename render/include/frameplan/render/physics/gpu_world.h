// GPU rigid-body physics (thesis 4.3.5, claims PH, C10): spheres and oriented boxes
// in the cubic room as GLSL 4.30 compute shaders, at the levels of sim/physics/settings.h.
//
// What the GPU path supports, against the CPU World (sim/physics/world.h):
//   shapes      spheres and oriented boxes, dynamic or static (mass 0: walls, ramps,
//               floors); inertia of uniform density as on the CPU (box m (b^2 + c^2) / 3),
//               in world space from the orientation. The room's six faces are walls.
//   state       float (the CPU keeps doubles): position, velocity, angular velocity and an
//               orientation quaternion integrated from w and renormalised every sub-step;
//               no applied forces or torques, no gyroscopic torque (as on the CPU).
//   broad phase uniform grid of cell edge 4 r_max + 2 slop (r_max: the largest bounding
//               radius, |half extents| for a box), hashed into a power-of-two table
//               (>= 2 N buckets): counts by atomic add, one work-group prefix sum, scatter,
//               then each bucket sorted by body index, so everything after is deterministic.
//               Static boxes larger than every dynamic body (walls, ramps) stay out of the
//               grid on a "large" list that every dynamic body tests (as the CPU's large list).
//   narrow      sphere-sphere, sphere-box (closest point), box-box by separating axes (15
//               axes; edge axes of near-parallel edges, |a x b| < 1e-3, skipped: the face axes
//               cover them) with the CPU's hysteresis towards face axes; a face axis clips the
//               incident face against the reference face's side planes and keeps at most 4
//               points (deepest, farthest, largest triangle either side; the CPU keeps up to
//               8), an edge axis gives one point; box-wall: the vertices within the margin of
//               each face (at most 4 kept). Sphere-wall as before. Contacts per body are capped
//               at kGpuMaxContactsPerBody (overflow counted, overflowed_contacts()).
//   solver      Jacobi with mass splitting: each body's inverse mass and inverse world inertia
//               are multiplied by its number of contact groups (a group: the points of one
//               pair or one room face), so simultaneous impulses cannot overshoot. Inside a
//               group the points are solved Jacobi-style too, on local copies of both bodies'
//               velocities, each impulse scaled by 1 / points, in 4 passes per sweep (1 for a
//               single point: sphere contacts are solved as before): symmetric, so a box stack keeps
//               x, z and orientation exactly; both bodies compute a group identically and take
//               the sum of its impulses at their true masses.
//               Angular terms from the contact offsets r_a, r_b; Coulomb friction on two
//               tangents (static below static_friction_speed_mps, kinetic above);
//               restitution above bounce_threshold_mps by Poisson's hypothesis as on the CPU
//               (the sweeps solve the compression, friction bounded by that impulse; the last
//               sweep adds e times the last two-sided sweep's normal impulse, on both bodies,
//               along the normal only); Baumgarte position correction
//               (position_correction of the penetration beyond linear_slop_m per sub-step); no
//               warm starting. Shock propagation in the second half of the iterations (as the
//               CPU): a group between two dynamic bodies whose normal is within acos 0.7 of
//               gravity is one-sided there: the upper body sees the lower one as immovable
//               (masses split among the groups that act on it in those sweeps), the lower one
//               gets no reaction; in Jacobi form support climbs one layer per iteration. It
//               keeps the 1:10000 mass-ratio box stack standing at high and very_high
//               (gpu_box_test.cpp pins it; GpuWorldOptions::shock_propagation = false shows
//               the same stack sinking).
//   continuous  speculative contacts at high and very_high, as on the CPU, but a body's
//               look-ahead against other grid bodies is capped at r_max per sub-step by the
//               grid (walls and large bodies: uncapped), so bodies faster than r_max / h can
//               pass through each other. A box's look-ahead adds |w| |half extents| h.
//   levels      sub-steps x iterations exactly as plan_for(level): very_high 2 x 8, high 1 x 12,
//               low 1 x 4 (discrete), off: the kinematic rules of settings.h on world-space
//               bounding boxes (no rotation), applied to each body from the pre-rule state of
//               its neighbours (Jacobi order; the CPU applies pairs one after another).
// Deterministic: the same scene and time step give the same bits (no atomics decide an order;
// a pair's manifold is computed by both bodies from the same inputs, lower index first).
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

inline constexpr int kGpuMaxContactsPerBody = 32;

// The buckets of the hashed grid for `bodies` bodies: the next power of two from
// max(1024, 2 bodies). Inline, so the cost models' copy (model/work_features.h, which
// counts them) is pinned to it by a test without linking the GPU paths.
inline std::size_t gpu_grid_buckets(std::size_t bodies) {
  std::size_t b = 1;
  while (b < 2 * bodies || b < 1024) b <<= 1;
  return b;
}

struct GpuWorkCounters {
  std::uint64_t steps = 0;
  std::uint64_t substeps = 0;
  std::uint64_t body_updates = 0;  // bodies integrated, summed over sub-steps
  std::uint64_t dispatches = 0;    // compute dispatches issued
};

struct GpuWorldOptions {
  // false: every iteration is two-sided (plain Jacobi); for tests that show what shock
  // propagation does.
  bool shock_propagation = true;
};

// One contact point of the last sub-step (Newtonian levels), as the solver saw it.
struct GpuContact {
  std::uint32_t body_a = 0;  // the lower body index of the pair
  std::int32_t body_b = 0;   // the other body, or -1 - face for a room face (2 axis + (0: -, 1: +))
  sim::Vec3 normal{};        // unit, from a towards b (into the face for a room face)
  double separation_m = 0;   // negative = penetration
  sim::Vec3 offset_a_m{};    // contact point minus a's centre, at detection
};

class GpuWorld {
 public:
  // The platform's context must be current whenever this object is used. Throws
  // std::invalid_argument when the settings or a body are invalid (BodyDesc::validate():
  // NaN or non-positive radius or half extents, ...) or a body lies outside the room.
  GpuWorld(Platform& platform, const sim::physics::PhysicsSettings& settings,
           const std::vector<sim::physics::BodyDesc>& bodies, const GpuWorldOptions& options = {});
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
  std::vector<sim::Quat> orientations() const;
  // Sum of 1/2 m v^2 + 1/2 w.I.w over dynamic bodies.
  double kinetic_energy_j() const;
  // Contact points in the last sub-step, counted in each body's list (a pair's point counts
  // for both bodies, except against large static boxes; at off: overlapping bounding boxes
  // and faces per body), and how many were dropped because a body had more than
  // kGpuMaxContactsPerBody.
  std::size_t contact_count() const;
  std::size_t overflowed_contacts() const;
  // The last sub-step's contact points, each once (empty at off).
  std::vector<GpuContact> contacts() const;

  double time_s() const;
  const sim::physics::PhysicsSettings& settings() const;
  const GpuWorkCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::render::physics
