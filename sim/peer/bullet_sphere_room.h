// The peer: Bullet (libbullet-dev, single precision, btSequentialImpulseConstraintSolver)
// running the very same body list as ours (physics/scenes.h), for the benchmark binary and
// one accuracy test only. Not part of frameplan_sim.
//
// Matching choices: the room's faces are six static planes; each sphere gets the body's
// kinetic friction and restitution, the planes friction 1 and restitution 1 (Bullet multiplies
// the two bodies' coefficients, so a sphere-wall contact gets the sphere's own values; two
// spheres get mu^2, ours the geometric mean mu); restitution velocity threshold equals ours;
// deactivation (sleeping) is off, because ours has none; one step of dt per call
// (stepSimulation(dt, 0)) with `solver_iterations` iterations (Bullet's default is 10).
#ifndef FRAMEPLAN_SIM_PEER_BULLET_SPHERE_ROOM_H_
#define FRAMEPLAN_SIM_PEER_BULLET_SPHERE_ROOM_H_

#include <memory>
#include <vector>

#include "frameplan/sim/math.h"
#include "frameplan/sim/physics/body.h"
#include "frameplan/sim/physics/settings.h"

namespace frameplan::sim::peer {

class BulletSphereRoom {
 public:
  // Spheres only (throws std::invalid_argument for a box or a static body).
  BulletSphereRoom(const std::vector<physics::BodyDesc>& bodies, const physics::PhysicsSettings& settings,
                   int solver_iterations = 10);
  ~BulletSphereRoom();
  BulletSphereRoom(const BulletSphereRoom&) = delete;
  BulletSphereRoom& operator=(const BulletSphereRoom&) = delete;

  void step(double dt_s);
  std::size_t body_count() const;
  Vec3 position(std::size_t i) const;
  Vec3 velocity(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace frameplan::sim::peer

#endif  // FRAMEPLAN_SIM_PEER_BULLET_SPHERE_ROOM_H_
