// Physics quality levels (thesis 4.3.5, claim PH, table T4.9) and world settings.
//
// The thesis names four levels: Off ("very basic": bounding boxes, simple edge detection and
// interaction rules), Low (75% fewer calculations), High (25% fewer) and Very High (none
// fewer). Here "calculations" is counted exactly: the number of constraint-solver sweeps a
// contact receives per time step, i.e. sub-steps x velocity iterations (LevelPlan below):
//
//   level       sub-steps  iterations  sweeps/step  vs very_high      continuous (speculative)
//   very_high       2          8           16          100%              yes
//   high            1         12           12           75% (25% fewer)  yes
//   low             1          4            4           25% (75% fewer)  no (discrete)
//   off             1          0            0            0%  kinematic rules, no Newton
//
// Collision detection runs once per sub-step, so very_high also does twice the broad- and
// narrow-phase work of high and low, and its sub-step (dt / 2) halves the integration error
// (symplectic Euler's error is g h t / 2 for a projectile). WorkCounters (world.h) count
// both, and tests pin the 25% / 75% ratios of contact solves.
//
// Distance level of detail (thesis F6: distant effects may drop quality): when
// `lod_distance` > 0, a contact whose bodies all lie farther than lod_distance from
// `viewer` gets only `far_iteration_fraction` of its level's iterations. Off by default, so
// the ratios above hold exactly unless a caller asks for it.
//
// Off: bodies move kinematically (position += velocity * dt, no mass, force, momentum or
// rotation). Rules: gravity adds g*dt to velocity; a bounding box leaving the room is put back
// and that velocity component reflected with the restitution; two overlapping bounding boxes
// are pushed apart along the axis of least overlap and exchange their velocity components on
// that axis (the equal-mass elastic rule), scaled by the restitution.
#ifndef FRAMEPLAN_SIM_PHYSICS_SETTINGS_H_
#define FRAMEPLAN_SIM_PHYSICS_SETTINGS_H_

#include <string>
#include <string_view>

#include "frameplan/sim/math.h"

namespace frameplan::sim::physics {

enum class PhysicsLevel { kOff, kLow, kHigh, kVeryHigh };

// Catalog ids: "off", "low", "high", "very_high".
std::string_view to_string(PhysicsLevel level);
// Throws std::invalid_argument naming the accepted ids.
PhysicsLevel parse_physics_level(std::string_view id);

// What one level computes per time step (see the table above).
struct LevelPlan {
  int substeps = 1;
  int velocity_iterations = 0;
  bool newtonian = false;
  bool speculative_contacts = false;  // continuous collision: no tunnelling
  int sweeps_per_step() const { return substeps * velocity_iterations; }
};
LevelPlan plan_for(PhysicsLevel level);

struct PhysicsSettings {
  PhysicsLevel level = PhysicsLevel::kVeryHigh;
  double room_size_m = 100.0;        // edge of the cubic room, centred on the origin
  bool room_walls = true;            // the room's six faces are static half-spaces
  Vec3 gravity_mps2{0.0, -9.81, 0.0};
  int threads = 0;                   // OpenMP threads; 0 = the OpenMP default (phases with little work use 1, world.h)
  bool adapt_threads = true;         // let the thread tuner run steps on 1 thread when that is faster (world.h)
  double linear_slop_m = 0.005;      // penetration left alone (keeps resting contact quiet)
  double position_correction = 0.2;  // fraction of penetration removed per sub-step (split impulse)
  double bounce_threshold_mps = 0.5; // closing speed below which restitution is ignored
  double static_friction_speed_mps = 0.01;  // tangential speed below which static friction applies
  // Distance level of detail (thesis F6), off while lod_distance_m == 0.
  Vec3 viewer{0.0, 0.0, 0.0};
  double lod_distance_m = 0.0;
  double far_iteration_fraction = 0.5;

  // Empty when valid; otherwise every problem, one per line.
  std::string validate() const;
  // Throws std::invalid_argument with validate()'s text.
  void check() const;
};

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_SETTINGS_H_
