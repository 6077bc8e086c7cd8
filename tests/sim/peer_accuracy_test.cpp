// Ours against the peer (Bullet) on the benchmark scene: the same accuracy measure,
// RMS position error after 1 s against our very_high at dt/16.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bullet_sphere_room.h"
#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim {
namespace {

using physics::PhysicsLevel;

template <typename A, typename B>
double rms_position_error(const A& a, const B& b, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = a.position(static_cast<physics::BodyId>(i)) - b.position(static_cast<physics::BodyId>(i));
    s += dot(d, d);
  }
  return n ? std::sqrt(s / static_cast<double>(n)) : 0.0;
}

// Free flight first: both integrators are symplectic Euler, error g h t / 2 (Bullet in float).
TEST(PeerAccuracy, BulletAndOursAgreeOnAProjectile) {
  physics::BodyDesc b;
  b.position_m = {-40, -40, 0};
  b.velocity_mps = {20, 25, 0};
  physics::PhysicsSettings s;
  s.level = PhysicsLevel::kLow;  // one sub-step, like Bullet
  physics::World ours(s);
  ours.add_body(b);
  peer::BulletSphereRoom bullet({b}, s);
  for (int k = 0; k < 180; ++k) {
    ours.step(1.0 / 60);
    bullet.step(1.0 / 60);
  }
  EXPECT_LT(length(ours.position(0) - bullet.position(0)), 1e-3);  // float rounding of Bullet
}

TEST(PeerAccuracy, VeryHighIsAtLeastAsAccurateAsBulletOnTheBenchmarkScene) {
  for (int n : {25, 125}) {  // 1000 and 10000: measure/benchmarks/physics_benchmark.cpp
    physics::SphereRoomScene scene;
    scene.bodies = n;
    physics::PhysicsSettings s;
    const double dt = 1.0 / 60;
    physics::World reference = physics::make_sphere_room(scene, s);
    for (int k = 0; k < 60 * 16; ++k) reference.step(dt / 16);
    physics::World ours = physics::make_sphere_room(scene, s);
    peer::BulletSphereRoom bullet(physics::sphere_room_bodies(scene), s);
    for (int k = 0; k < 60; ++k) {
      ours.step(dt);
      bullet.step(dt);
    }
    const double e_ours = rms_position_error(ours, reference, static_cast<std::size_t>(n));
    const double e_bullet = rms_position_error(bullet, reference, static_cast<std::size_t>(n));
    std::printf("[ info     ] N=%d RMS position error after 1 s: ours very_high %.4f m, Bullet %.4f m\n", n, e_ours,
                e_bullet);
    EXPECT_LE(e_ours, e_bullet) << "N=" << n;
  }
}

}  // namespace
}  // namespace frameplan::sim
