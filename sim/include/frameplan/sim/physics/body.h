// A rigid body's description: shape, mass, material and initial state.
//
// Shapes are spheres and oriented boxes (the thesis's "interacting objects"). Mass 0 makes a
// body static (infinite mass: walls, slopes, floors). Inertia comes from the shape with
// uniform density: sphere 2/5 m r^2, box m (b^2 + c^2) / 3 with half extents a, b, c.
#ifndef FRAMEPLAN_SIM_PHYSICS_BODY_H_
#define FRAMEPLAN_SIM_PHYSICS_BODY_H_

#include <cstdint>
#include <string>

#include "frameplan/sim/math.h"

namespace frameplan::sim::physics {

enum class Shape : std::uint8_t { kSphere, kBox };

struct Material {
  double static_friction = 0.6;   // Coulomb coefficient while sliding speed < threshold
  double kinetic_friction = 0.5;  // while sliding
  double restitution = 0.3;       // 0 = plastic, 1 = elastic
};

struct BodyDesc {
  Shape shape = Shape::kSphere;
  double radius_m = 0.5;                    // spheres
  Vec3 half_extents_m{0.5, 0.5, 0.5};       // boxes
  double mass_kg = 1.0;                     // 0 = static
  Vec3 position_m{};
  Quat orientation{};
  Vec3 velocity_mps{};
  Vec3 angular_velocity_radps{};
  Material material{};

  // Empty when valid; otherwise every problem, one per line (NaN, negative, ...).
  std::string validate() const;
};

using BodyId = std::uint32_t;

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_BODY_H_
