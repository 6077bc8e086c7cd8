// Rigid-body world (thesis PH): Newtonian quantities, levels, determinism, work.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim::physics {
namespace {

constexpr double kG = 9.81;

PhysicsSettings settings(PhysicsLevel level, double room = 100) {
  PhysicsSettings s;
  s.level = level;
  s.room_size_m = room;
  return s;
}

BodyDesc ball(Vec3 p, Vec3 v = {}, double r = 0.5, double m = 1) {
  BodyDesc b;
  b.shape = Shape::kSphere;
  b.radius_m = r;
  b.mass_kg = m;
  b.position_m = p;
  b.velocity_mps = v;
  return b;
}

BodyDesc crate(Vec3 p, Vec3 he, double m = 1) {
  BodyDesc b;
  b.shape = Shape::kBox;
  b.half_extents_m = he;
  b.mass_kg = m;
  b.position_m = p;
  return b;
}

TEST(World, ZeroObjectsStep) {
  for (PhysicsLevel l : {PhysicsLevel::kOff, PhysicsLevel::kLow, PhysicsLevel::kVeryHigh}) {
    World w(settings(l));
    for (int k = 0; k < 10; ++k) w.step(1.0 / 60);
    EXPECT_EQ(w.body_count(), 0u);
    EXPECT_EQ(w.contact_count(), 0u);
    EXPECT_EQ(w.kinetic_energy_j(), 0.0);
    EXPECT_NEAR(w.time_s(), 10.0 / 60, 1e-12);
  }
}

// Projectile: symplectic Euler gives x0 + v0 t + g t^2 / 2 + g h t / 2 exactly (h = sub-step),
// so the error against the closed form is g h t / 2, shrinking with the sub-step.
TEST(World, ProjectileFollowsClosedFormToFirstOrder) {
  const Vec3 p0{-40, -40, 0}, v0{20, 25, 0};
  const double dt = 1.0 / 60;
  const int steps = 180;
  const double t = steps * dt;
  for (PhysicsLevel l : {PhysicsLevel::kOff, PhysicsLevel::kLow, PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    World w(settings(l));
    const BodyId id = w.add_body(ball(p0, v0));
    for (int k = 0; k < steps; ++k) w.step(dt);
    const double h = dt / plan_for(l).substeps;
    const double exact_y = p0.y + v0.y * t - 0.5 * kG * t * t;
    EXPECT_NEAR(w.position(id).x, p0.x + v0.x * t, 1e-9) << to_string(l);
    EXPECT_NEAR(w.position(id).y - exact_y, -0.5 * kG * h * t, 1e-9) << to_string(l);
    EXPECT_NEAR(w.velocity(id).y, v0.y - kG * t, 1e-9) << to_string(l);
  }
}

// F = m a and momentum p = m v under an applied force (gravity off).
TEST(World, AppliedForceAcceleratesByForceOverMass) {
  PhysicsSettings s = settings(PhysicsLevel::kVeryHigh);
  s.gravity_mps2 = {};
  World w(s);
  const BodyId id = w.add_body(ball({0, 0, 0}, {}, 0.5, 2.0));
  for (int k = 0; k < 60; ++k) {
    w.apply_force(id, {10, 0, 0});
    w.step(1.0 / 60);
  }
  EXPECT_NEAR(w.velocity(id).x, 5.0, 1e-12);            // a = 5 m/s^2 for 1 s
  EXPECT_NEAR(w.mass(id) * w.velocity(id).x, 10.0, 1e-12);  // impulse F t = 10 N s
  w.step(1.0 / 60);  // forces last one step only
  EXPECT_NEAR(w.velocity(id).x, 5.0, 1e-12);
}

// Head-on elastic collision of equal masses: velocities exchange, momentum and energy kept.
TEST(World, ElasticHeadOnCollisionExchangesVelocities) {
  for (PhysicsLevel l : {PhysicsLevel::kLow, PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    PhysicsSettings s = settings(l);
    s.gravity_mps2 = {};
    World w(s);
    BodyDesc a = ball({-2, 0, 0}, {3, 0, 0}), b = ball({2, 0, 0}, {-1, 0, 0});
    a.material = b.material = {0, 0, 1.0};
    const BodyId ia = w.add_body(a), ib = w.add_body(b);
    for (int k = 0; k < 120; ++k) w.step(1.0 / 60);
    EXPECT_NEAR(w.velocity(ia).x, -1, 1e-9) << to_string(l);
    EXPECT_NEAR(w.velocity(ib).x, 3, 1e-9) << to_string(l);
    EXPECT_NEAR(w.velocity(ia).x + w.velocity(ib).x, 2, 1e-12) << to_string(l);
    EXPECT_NEAR(w.kinetic_energy_j(), 0.5 * 9 + 0.5 * 1, 1e-9) << to_string(l);
  }
}

// Restitution: a ball dropped from height H rebounds to about e^2 H.
TEST(World, RestitutionSetsReboundHeight) {
  World w(settings(PhysicsLevel::kVeryHigh));
  BodyDesc b = ball({0, -40, 0});
  b.material.restitution = 0.6;
  const BodyId id = w.add_body(b);
  const double drop = -40 - (-50 + 0.5);  // 9.5 m above resting height
  double peak = -1e9;
  bool bounced = false;
  for (int k = 0; k < 360; ++k) {  // falls 1.39 s, rises 0.83 s
    w.step(1.0 / 120);
    if (w.velocity(id).y > 0) bounced = true;
    if (bounced) peak = std::max(peak, w.position(id).y);
  }
  ASSERT_TRUE(bounced);
  const double rebound = peak - (-50 + 0.5);
  EXPECT_NEAR(rebound / drop, 0.36, 0.36 * 0.05);  // 5%
}

// Kinetic friction: a box sliding on the floor stops after v0^2 / (2 mu_k g).
TEST(World, KineticFrictionStopsASlidingBoxAtTheAnalyticDistance) {
  World w(settings(PhysicsLevel::kVeryHigh));
  BodyDesc b = crate({0, -49.5, 0}, {0.5, 0.5, 0.5});
  b.velocity_mps = {6, 0, 0};
  b.material = {0.4, 0.3, 0.0};
  const BodyId id = w.add_body(b);
  for (int k = 0; k < 300; ++k) w.step(1.0 / 120);
  const double expected = 36.0 / (2 * 0.3 * kG);
  EXPECT_NEAR(w.position(id).x, expected, expected * 0.02);  // 2%
  EXPECT_LT(std::fabs(w.velocity(id).x), 1e-3);
  EXPECT_LT(std::fabs(w.angular_velocity(id).z), 1e-2);
}

TEST(World, DeterministicForSeedAndThreadCount) {
  SphereRoomScene scene;
  scene.bodies = 300;
  scene.room_size_m = 20;
  scene.seed = 42;
  auto run = [&](int threads) {
    PhysicsSettings s;
    s.threads = threads;
    World w = make_sphere_room(scene, s);
    for (int k = 0; k < 120; ++k) w.step(1.0 / 60);
    std::vector<double> state;
    for (BodyId i = 0; i < w.body_count(); ++i) {
      const Vec3 p = w.position(i), v = w.velocity(i);
      state.insert(state.end(), {p.x, p.y, p.z, v.x, v.y, v.z});
    }
    return state;
  };
  const auto a = run(1), b = run(1), c = run(2);
  EXPECT_EQ(a, b);  // bitwise
  EXPECT_EQ(a, c);  // and, by construction, across thread counts
  SphereRoomScene other = scene;
  other.seed = 43;
  EXPECT_NE(sphere_room_bodies(scene)[0].position_m.x, sphere_room_bodies(other)[0].position_m.x);
}

// Large enough for every phase to have work for two threads (world.cpp): the results do not
// depend on the thread count, nor on the thread tuner's choices (settings.adapt_threads).
TEST(World, ParallelPhasesGiveBitwiseTheResultsOfOneThread) {
  SphereRoomScene scene;
  scene.bodies = 6000;
  scene.room_size_m = 40;
  scene.seed = 5;
  auto run = [&](int threads, bool adapt, std::uint64_t* parallel) {
    PhysicsSettings s;
    s.threads = threads;
    s.adapt_threads = adapt;
    World w = make_sphere_room(scene, s);
    for (int k = 0; k < 40; ++k) w.step(1.0 / 60);
    *parallel = w.counters().parallel_regions;
    std::vector<double> state;
    for (BodyId i = 0; i < w.body_count(); ++i) {
      const Vec3 p = w.position(i), v = w.velocity(i), a = w.angular_velocity(i);
      state.insert(state.end(), {p.x, p.y, p.z, v.x, v.y, v.z, a.x, a.y, a.z});
    }
    return state;
  };
  std::uint64_t p1 = 0, p2 = 0, p2_adapt = 0;
  const auto one = run(1, false, &p1), two = run(2, false, &p2), tuned = run(2, true, &p2_adapt);
  EXPECT_EQ(p1, 0u);
  // 2 sub-steps x the 4 body and pair phases every step, and the solver in most (395 of 400).
  EXPECT_GT(p2, 40u * 2u * 4u);
  EXPECT_EQ(p2_adapt, p2);       // counted whether or not the tuner ran them on one thread
  EXPECT_TRUE(one == two) << "2 threads differ from 1";
  EXPECT_TRUE(one == tuned) << "the thread tuner changed the results";
}

// The "fewer calculations" of settings.h, counted: contact solves per step on a scene whose
// contacts do not change (boxes at rest on the floor).
TEST(World, ContactSolvesAreQuarterAndThreeQuartersOfVeryHigh) {
  auto solves = [](PhysicsLevel l, double lod) {
    PhysicsSettings s = settings(l);
    s.lod_distance_m = lod;
    s.viewer = {-40, -49, 0};
    World w(s);
    w.add_body(crate({-40, -49.5, 0}, {0.5, 0.5, 0.5}));
    w.add_body(crate({40, -49.5, 0}, {0.5, 0.5, 0.5}));
    for (int k = 0; k < 30; ++k) w.step(1.0 / 60);  // settle
    w.reset_counters();
    w.step(1.0 / 60);
    if (l != PhysicsLevel::kOff) {
      EXPECT_EQ(w.contact_count(), 8u) << to_string(l);
    }
    return w.counters().contact_solves;
  };
  const auto full = solves(PhysicsLevel::kVeryHigh, 0);
  EXPECT_EQ(full, 8u * 16u);
  EXPECT_EQ(4 * solves(PhysicsLevel::kLow, 0), full);
  EXPECT_EQ(4 * solves(PhysicsLevel::kHigh, 0), 3 * full);
  EXPECT_EQ(solves(PhysicsLevel::kOff, 0), 0u);
  // F6 distance level of detail: the far box's 4 contacts get half the iterations.
  EXPECT_EQ(solves(PhysicsLevel::kVeryHigh, 10), 4u * 16u + 4u * 8u);
}

// Off: kinematic motion and interaction rules on bounding boxes, no rotation.
TEST(World, OffLevelUsesBoundingBoxRules) {
  PhysicsSettings s = settings(PhysicsLevel::kOff, 20);
  s.gravity_mps2 = {};
  World w(s);
  BodyDesc a = crate({-2, 0, 0}, {0.5, 0.5, 0.5}), b = crate({2, 0, 0}, {0.5, 0.5, 0.5});
  a.velocity_mps = {2, 0, 0};
  a.angular_velocity_radps = {0, 3, 0};
  b.velocity_mps = {-1, 0, 0};
  a.material.restitution = b.material.restitution = 1.0;
  const BodyId ia = w.add_body(a), ib = w.add_body(b);
  for (int k = 0; k < 120; ++k) w.step(1.0 / 60);
  EXPECT_NEAR(w.velocity(ia).x, -1, 1e-12);  // exchanged
  EXPECT_NEAR(w.velocity(ib).x, 2, 1e-12);
  EXPECT_EQ(w.orientation(ia).w, 1.0);      // no rotation at off
  // A box that leaves the room is put back and reflected.
  for (int k = 0; k < 600; ++k) w.step(1.0 / 60);
  for (BodyId i : {ia, ib}) {
    EXPECT_LE(std::fabs(w.position(i).x), 10 - 0.5 + 1e-9);
  }
}

}  // namespace
}  // namespace frameplan::sim::physics
