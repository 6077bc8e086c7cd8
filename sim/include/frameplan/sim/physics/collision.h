// Narrow phase: contact manifolds between two shapes, and between a shape and the room.
//
// Sphere-sphere and sphere-box are closed form; box-box uses the separating axis test over
// the 15 candidate axes (3 face normals of each box, 9 edge cross products). The axis of
// least penetration decides the manifold: a face axis clips the incident face against the
// reference face's side planes (up to 8 points); an edge axis gives the closest points of
// the two edges (1 point). Face axes are preferred unless an edge axis separates clearly more,
// which keeps stacked boxes on stable four-point manifolds.
//
// `margin_m` keeps points whose separation is positive but below the margin: the solver
// treats them as speculative contacts (continuous collision, world.h), or as resting
// contacts that would otherwise flicker in and out.
#ifndef FRAMEPLAN_SIM_PHYSICS_COLLISION_H_
#define FRAMEPLAN_SIM_PHYSICS_COLLISION_H_

#include <cstdint>

#include "frameplan/sim/math.h"
#include "frameplan/sim/physics/body.h"

namespace frameplan::sim::physics {

struct ShapeInstance {
  Shape shape = Shape::kSphere;
  Vec3 position_m{};
  Mat3 rotation{};  // body to world
  double radius_m = 0.5;
  Vec3 half_extents_m{0.5, 0.5, 0.5};
};

struct ContactPoint {
  Vec3 point_m{};          // world space, midway between the two surfaces
  double separation_m = 0;  // negative = penetration
  std::uint16_t feature = 0;  // stable id within the pair, for warm starting
};

struct Manifold {
  static constexpr int kMaxPoints = 8;
  Vec3 normal{};  // unit, from A towards B
  int count = 0;
  ContactPoint points[kMaxPoints];
};

// Fills `out` and returns true when some point lies within `margin_m`.
bool collide(const ShapeInstance& a, const ShapeInstance& b, double margin_m, Manifold* out);

// Contacts of `a` with one face of the room (cube of half edge `half_room_m` centred on the
// origin). wall = 2 * axis + (0 for the -half face, 1 for the +half face). The normal points
// from the body into the wall.
bool collide_wall(const ShapeInstance& a, int wall, double half_room_m, double margin_m,
                  Manifold* out);

}  // namespace frameplan::sim::physics

#endif  // FRAMEPLAN_SIM_PHYSICS_COLLISION_H_
