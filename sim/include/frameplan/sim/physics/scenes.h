// Reproducible scenes shared by tests, the accuracy report and the benchmarks (ours and the
// Bullet peer run the very same body list).
#ifndef FRAMEPLAN_SIM_PHYSICS_SCENES_H_
#define FRAMEPLAN_SIM_PHYSICS_SCENES_H_

#include <cstdint>
#include <vector>

#include "frameplan/sim/physics/body.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim::physics {

// N spheres at random, non-overlapping positions in the lower part of the room, with random
// velocities: the benchmark scene ("N spheres in a box").
struct SphereRoomScene {
  int bodies = 125;
  std::uint64_t seed = 1;
  double room_size_m = 100.0;
  double radius_m = 0.5;
  double max_speed_mps = 5.0;
  double fill_height_fraction = 0.5;  // spheres start in the lowest fraction of the room
  Material material{0.5, 0.4, 0.5};

  // Throws std::invalid_argument on negative or NaN fields.
  void check() const;
};

std::vector<BodyDesc> sphere_room_bodies(const SphereRoomScene& scene);

// A world with `settings` holding the scene's bodies (settings.room_size_m is replaced by the
// scene's room size).
World make_sphere_room(const SphereRoomScene& scene, PhysicsSettings settings);

// The sphere-room scene with every `box_every`-th body (indices 0, box_every, 2 box_every,
// ...) turned into an oriented box of `half_extents_m`, same position, velocity, mass and
// material; box i is turned by 0.37 i rad about the axis (1, 0.5 + 0.1 (i mod 7), 0.3), so
// the orientations are deterministic and spread over the sphere of rotations. A box's bounding
// radius |half_extents_m| must not exceed the spheres' radius, so the bodies start apart. The
// defaults (every second body, half extents (0.3, 0.3, 0.25): bounding radius 0.49 m < 0.5 m)
// are the boxes scene of the GPU benchmarks (BM_PhysicsBoxes*), the accuracy report's box rows
// (accuracy.h) and the box tests.
struct BoxRoomScene {
  SphereRoomScene room{};
  Vec3 half_extents_m{0.3, 0.3, 0.25};
  int box_every = 2;

  // Throws std::invalid_argument (room.check(), non-positive or NaN half extents, a bounding
  // radius above room.radius_m, box_every < 1).
  void check() const;
};

std::vector<BodyDesc> box_room_bodies(const BoxRoomScene& scene);

// As make_sphere_room, with the box-room bodies.
World make_box_room(const BoxRoomScene& scene, PhysicsSettings settings);

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_SCENES_H_
