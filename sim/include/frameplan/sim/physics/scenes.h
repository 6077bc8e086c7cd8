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
// velocities: the benchmark scene of issue 5 ("N spheres in a box").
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

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_SCENES_H_
