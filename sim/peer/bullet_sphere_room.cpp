#include "bullet_sphere_room.h"

#include <btBulletDynamicsCommon.h>

#include <stdexcept>

namespace frameplan::sim::peer {

struct BulletSphereRoom::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> states;
  std::vector<std::unique_ptr<btRigidBody>> walls;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
    for (auto& w : walls) world.removeRigidBody(w.get());
  }
};

BulletSphereRoom::BulletSphereRoom(const std::vector<physics::BodyDesc>& bodies,
                                   const physics::PhysicsSettings& s, int solver_iterations)
    : impl_(std::make_unique<Impl>()) {
  s.check();
  Impl& m = *impl_;
  m.world.setGravity(btVector3(static_cast<btScalar>(s.gravity_mps2.x), static_cast<btScalar>(s.gravity_mps2.y),
                               static_cast<btScalar>(s.gravity_mps2.z)));
  m.world.getSolverInfo().m_numIterations = solver_iterations;
  m.world.getSolverInfo().m_restitutionVelocityThreshold = static_cast<btScalar>(s.bounce_threshold_mps);
  const auto half = static_cast<btScalar>(0.5 * s.room_size_m);
  for (int w = 0; w < 6; ++w) {
    btVector3 n(0, 0, 0);
    n[w / 2] = (w % 2 == 0) ? 1 : -1;  // pointing into the room
    m.shapes.push_back(std::make_unique<btStaticPlaneShape>(n, -half));
    btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, m.shapes.back().get());
    info.m_friction = 1;
    info.m_restitution = 1;
    m.walls.push_back(std::make_unique<btRigidBody>(info));
    m.world.addRigidBody(m.walls.back().get());
  }
  for (const physics::BodyDesc& b : bodies) {
    if (b.shape != physics::Shape::kSphere || b.mass_kg <= 0) {
      throw std::invalid_argument("bullet peer: spheres with mass only");
    }
    m.shapes.push_back(std::make_unique<btSphereShape>(static_cast<btScalar>(b.radius_m)));
    btVector3 inertia;
    m.shapes.back()->calculateLocalInertia(static_cast<btScalar>(b.mass_kg), inertia);
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(static_cast<btScalar>(b.position_m.x), static_cast<btScalar>(b.position_m.y),
                          static_cast<btScalar>(b.position_m.z)));
    m.states.push_back(std::make_unique<btDefaultMotionState>(t));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(b.mass_kg), m.states.back().get(),
                                                  m.shapes.back().get(), inertia);
    info.m_friction = static_cast<btScalar>(b.material.kinetic_friction);
    info.m_restitution = static_cast<btScalar>(b.material.restitution);
    m.bodies.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = m.bodies.back().get();
    body->setLinearVelocity(btVector3(static_cast<btScalar>(b.velocity_mps.x), static_cast<btScalar>(b.velocity_mps.y),
                                      static_cast<btScalar>(b.velocity_mps.z)));
    body->setActivationState(DISABLE_DEACTIVATION);
    m.world.addRigidBody(body);
  }
}

BulletSphereRoom::~BulletSphereRoom() = default;

void BulletSphereRoom::step(double dt_s) { impl_->world.stepSimulation(static_cast<btScalar>(dt_s), 0); }
std::size_t BulletSphereRoom::body_count() const { return impl_->bodies.size(); }
Vec3 BulletSphereRoom::position(std::size_t i) const {
  const btVector3& p = impl_->bodies.at(i)->getCenterOfMassPosition();
  return {p.x(), p.y(), p.z()};
}
Vec3 BulletSphereRoom::velocity(std::size_t i) const {
  const btVector3& v = impl_->bodies.at(i)->getLinearVelocity();
  return {v.x(), v.y(), v.z()};
}

}  // namespace frameplan::sim::peer
