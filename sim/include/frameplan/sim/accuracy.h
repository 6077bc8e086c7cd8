// What accuracy costs in time: for each quality level, an error against a reference
// and the wall time per step. `frameplan accuracy --subsystem physics|particles` prints these
// rows.
//
// Physics: a scene run for `duration_s` at each level with time step dt, against very_high at
// dt/16 (CPU World, double precision). Two scenes (PhysicsAccuracyScene):
//   sphere_room  125 spheres in the 100 m room (physics/scenes.h SphereRoomScene), 1 s;
//   box_room     the same 125 bodies with every second one an oriented box (BoxRoomScene,
//                the benchmarks' boxes scene), 1 s (box_room_accuracy_options()).
// error = position_error_m = RMS position difference over bodies (m); velocity_error_mps =
// RMS velocity difference (m/s); for scenes with boxes also orientation_error_rad = RMS over
// the boxes of the angle of the rotation between the level's and the reference's orientation
// (rad). Colliding bodies are chaotic, so keep the duration short (default 1 s): the error then
// measures integration and contact error, not divergence of trajectories. Measured for the box
// room (a very_high dt/16 run with the boxes started lower, against the reference): after 1 s
// (28 of 125 bodies have had a contact) a 1e-9 m nudge is 7.5e-10 m RMS, a 1 mm nudge 0.94 mm
// (low's error: 0.14 m): no growth; at 2 s they have grown to 1.8e-7 m and 8 mm, and every
// level's error approaches the scale of the motion (0.5-1.4 m). Hence 1 s for both scenes
// (tests/sim/accuracy_test.cpp pins it). In free fall (the first 0.5 s, nearly all bodies)
// the position error is symplectic Euler's g h t / 2 (h the sub-step).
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
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frameplan/sim/particles/settings.h"
#include "frameplan/sim/physics/scenes.h"

namespace frameplan::sim {

struct AccuracyRow {
  std::string level;          // catalog id
  double error = 0.0;         // the headline error, see error_measure
  double position_error_m = 0.0;
  double velocity_error_mps = 0.0;
  // Physics scenes with boxes: RMS angle between orientations over the boxes (rad).
  std::optional<double> orientation_error_rad;
  double time_per_step_s = 0.0;
  std::uint64_t steps = 0;
  std::string error_measure;
  std::string scene;  // physics: "sphere_room" or "box_room"; particles: the emitter's name
};

enum class PhysicsAccuracyScene { kSphereRoom, kBoxRoom };
std::string_view to_string(PhysicsAccuracyScene scene);  // "sphere_room", "box_room"
// Throws std::invalid_argument naming the accepted ids.
PhysicsAccuracyScene parse_physics_accuracy_scene(std::string_view id);

struct PhysicsAccuracyOptions {
  PhysicsAccuracyScene which = PhysicsAccuracyScene::kSphereRoom;
  physics::SphereRoomScene scene{};    // the bodies when which = kSphereRoom
  physics::BoxRoomScene box_scene{};   // the bodies when which = kBoxRoom
  double dt_s = 1.0 / 60.0;
  double duration_s = 1.0;
  int threads = 0;
  void check() const;  // throws std::invalid_argument
  std::vector<physics::BodyDesc> bodies() const;  // of the chosen scene
  double room_size_m() const;                     // of the chosen scene
};

// The box-room rows' options: BoxRoomScene defaults (125 bodies, 63 of them boxes), 1 s at
// 60 Hz.
PhysicsAccuracyOptions box_room_accuracy_options();

// The state physics errors are measured on: per body, in body order.
struct PhysicsState {
  std::vector<Vec3> positions_m;
  std::vector<Vec3> velocities_mps;
  std::vector<Quat> orientations;
  std::vector<bool> is_box;
};
// Throws std::invalid_argument when `bodies` (the world's bodies, for their shapes) has another
// count than the world.
PhysicsState physics_state(const physics::World& world, const std::vector<physics::BodyDesc>& bodies);

// The reference of the physics rows: the options' scene at very_high, dt/16, for the same
// duration (CPU World, double precision).
PhysicsState physics_reference(const PhysicsAccuracyOptions& options);

// The angle of the rotation taking a to b (rad, in [0, pi]); q and -q are the same rotation.
double orientation_angle_rad(const Quat& a, const Quat& b);

// RMS position, velocity and (when `reference` has boxes) orientation errors of `run`
// against `reference`, in a row (level, time and measure left empty). Throws
// std::invalid_argument when the two have different body counts.
AccuracyRow physics_error(const PhysicsState& run, const PhysicsState& reference);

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

// Rows for off, low, high, very_high of options.which. `reference`: physics_reference(options)
// when the caller has it already (the CLI shares it between the CPU and GPU rows); computed
// here when null.
std::vector<AccuracyRow> physics_accuracy(const PhysicsAccuracyOptions& options,
                                          const PhysicsState* reference = nullptr);
// Rows for low, medium, high, very_high.
std::vector<AccuracyRow> particles_accuracy(const ParticleAccuracyOptions& options);

}  // namespace frameplan::sim

#endif  // FRAMEPLAN_SIM_ACCURACY_H_
