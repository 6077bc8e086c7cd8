// Hard cases that must stay numerically stable, each with its stated bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim::physics {
namespace {

constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;
const PhysicsLevel kNewtonian[] = {PhysicsLevel::kLow, PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh};

BodyDesc crate(Vec3 p, Vec3 he, double m, Quat q = {}) {
  BodyDesc b;
  b.shape = Shape::kBox;
  b.half_extents_m = he;
  b.mass_kg = m;
  b.position_m = p;
  b.orientation = q;
  return b;
}

BodyDesc ball(Vec3 p, double r, double m) {
  BodyDesc b;
  b.position_m = p;
  b.radius_m = r;
  b.mass_kg = m;
  return b;
}

double tilt(const Quat& q) {  // angle between the body's up axis and world up
  return std::acos(std::clamp(q.rotate({0, 1, 0}).y, -1.0, 1.0));
}

// A 10000 kg box on a 1 kg box on the floor: plain PGS lets the heavy box sink at nearly g
// (its convergence factor is M / (M + m)); the shock-propagation sweeps keep it up, their
// one-sided impulses warm started (world.h).
// Bounds at high and very_high over 10 s: sinks < 1 cm (the slop is 5 mm per contact),
// drifts sideways < 5 mm, tilts < 5 mrad, moves < 1 cm/s.
TEST(HardCases, MassRatio1To10000StackStands) {
  for (PhysicsLevel l : {PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    PhysicsSettings s;
    s.level = l;
    World w(s);
    const BodyId light = w.add_body(crate({0, -49.5, 0}, {0.5, 0.5, 0.5}, 1.0));
    const BodyId heavy = w.add_body(crate({0, -48.5, 0}, {0.5, 0.5, 0.5}, 10000.0));
    for (int k = 0; k < 600; ++k) w.step(1.0 / 60);
    EXPECT_GT(w.position(heavy).y, -48.5 - 0.015) << to_string(l);
    EXPECT_GT(w.position(light).y, -49.5 - 0.01) << to_string(l);
    EXPECT_LT(w.max_penetration_m(), 0.01) << to_string(l);
    EXPECT_LT(std::fabs(w.position(heavy).x) + std::fabs(w.position(heavy).z), 5e-3) << to_string(l);
    EXPECT_LT(tilt(w.orientation(heavy)), 5e-3) << to_string(l);
    EXPECT_LT(length(w.velocity(heavy)), 1e-2) << to_string(l);
  }
}

// The same stack at low (4 iterations, the last 2 shock sweeps) for 60 s, bounds on the worst
// value over every step. Measured: sink 0.10 mm, tilt 0.18 mrad, drift 0.28 mm, penetration
// 0.19 mm. Before the shock impulses were warm started it crept sideways 2.8 cm in 10 s (5.7 cm
// in 60 s) with a steady 0.01 rad/s spin, sank 5.7 mm and tilted 2.2 mrad.
TEST(HardCases, MassRatio1To10000StackStandsAtLowFor60s) {
  PhysicsSettings s;
  s.level = PhysicsLevel::kLow;
  World w(s);
  const BodyId light = w.add_body(crate({0, -49.5, 0}, {0.5, 0.5, 0.5}, 1.0));
  const BodyId heavy = w.add_body(crate({0, -48.5, 0}, {0.5, 0.5, 0.5}, 10000.0));
  double sink = 0, worst_tilt = 0, drift = 0, pen = 0;
  for (int k = 0; k < 3600; ++k) {
    w.step(1.0 / 60);
    sink = std::max(sink, -48.5 - w.position(heavy).y);
    worst_tilt = std::max(worst_tilt, tilt(w.orientation(heavy)));
    drift = std::max(drift, std::fabs(w.position(heavy).x) + std::fabs(w.position(heavy).z));
    pen = std::max(pen, w.max_penetration_m());
  }
  EXPECT_LT(sink, 1e-3);
  EXPECT_GT(w.position(light).y, -49.5 - 1e-3);
  EXPECT_LT(worst_tilt, 2e-3);  // standing: toppling passes 0.79 rad
  EXPECT_LT(drift, 3e-3);
  EXPECT_LT(pen, 2e-3);
  EXPECT_LT(length(w.velocity(heavy)), 1e-3);
  EXPECT_LT(length(w.angular_velocity(heavy)), 1e-3);
}

// 200 m/s against a 0.1 m wall: 1.67 m per sub-step at 60 Hz, 16 wall thicknesses. The
// continuous levels (high, very_high) must never let the ball past the wall's front face.
TEST(HardCases, BodyAt200MpsDoesNotTunnelThroughThinWall) {
  for (PhysicsLevel l : {PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    PhysicsSettings s;
    s.level = l;
    s.gravity_mps2 = {};
    World w(s);
    w.add_body(crate({10, 0, 0}, {0.05, 5, 5}, 0.0));  // static wall, front face at x = 9.95
    BodyDesc b = ball({0, 0, 0}, 0.1, 1.0);
    b.velocity_mps = {200, 0, 0};
    b.material.restitution = 0.5;
    const BodyId id = w.add_body(b);
    double max_x = -1e9;
    for (int k = 0; k < 10; ++k) {  // hits at 0.05 s, then 12 m back before the room's wall
      w.step(1.0 / 60);
      max_x = std::max(max_x, w.position(id).x);
    }
    EXPECT_LE(max_x, 9.95 - 0.1 + 0.01) << to_string(l);  // ball surface at most 1 cm in
    EXPECT_LT(w.velocity(id).x, 0.0) << to_string(l);     // it bounced
    EXPECT_NEAR(w.velocity(id).x, -100.0, 1.0) << to_string(l);  // with e = 0.5
  }
}

// Resting contact: boxes (one stacked), a sphere, for 10 s at 60 Hz. Bound after the first
// second: every speed < 1e-3 m/s and every position within 1e-4 m of where it was at 1 s.
TEST(HardCases, RestingContactHasNoJitterAfterTenSeconds) {
  for (PhysicsLevel l : kNewtonian) {
    PhysicsSettings s;
    s.level = l;
    World w(s);
    w.add_body(crate({0, -49.5, 0}, {0.5, 0.5, 0.5}, 1.0));
    w.add_body(crate({0, -48.5, 0}, {0.5, 0.5, 0.5}, 1.0));
    w.add_body(crate({3, -49.75, 0}, {1.0, 0.25, 0.5}, 5.0));
    w.add_body(ball({-3, -49.5, 0}, 0.5, 1.0));
    for (int k = 0; k < 60; ++k) w.step(1.0 / 60);
    std::vector<Vec3> at_1s;
    for (BodyId i = 0; i < w.body_count(); ++i) at_1s.push_back(w.position(i));
    double max_speed = 0, max_drift = 0;
    for (int k = 60; k < 600; ++k) {
      w.step(1.0 / 60);
      for (BodyId i = 0; i < w.body_count(); ++i) {
        max_speed = std::max(max_speed, length(w.velocity(i)));
        max_drift = std::max(max_drift, length(w.position(i) - at_1s[i]));
      }
    }
    EXPECT_LT(max_speed, 1e-3) << to_string(l);
    EXPECT_LT(max_drift, 1e-4) << to_string(l);
  }
}

// Time step 1e-5 s: a box dropped 0.1 m lands on the floor beside a resting sphere.
TEST(HardCases, TimeStep1e5IsStable) {
  for (PhysicsLevel l : {PhysicsLevel::kLow, PhysicsLevel::kVeryHigh}) {
    PhysicsSettings s;
    s.level = l;
    World w(s);
    const BodyId box = w.add_body(crate({0, -49.4, 0}, {0.5, 0.5, 0.5}, 1.0));
    const BodyId sph = w.add_body(ball({2, -49.5, 0}, 0.5, 1.0));
    for (int k = 0; k < 30000; ++k) w.step(1e-5);  // 0.3 s
    EXPECT_NEAR(w.position(box).y, -49.5, 2e-3) << to_string(l);
    EXPECT_LT(length(w.velocity(box)), 0.05) << to_string(l);
    EXPECT_NEAR(w.position(sph).y, -49.5, 1e-3) << to_string(l);
    EXPECT_LT(w.max_penetration_m(), 0.002) << to_string(l);
  }
}

// Time step 0.1 s: boxes and spheres dropped into a 10 m room stay bounded: nothing leaves
// the room, penetration < 5 cm, kinetic energy after 10 s < 1 J for the 8 kg of bodies (low,
// with 4 iterations at h = 0.1 s, still jiggles at about 0.6 J; high and very_high settle
// below 0.3 J).
TEST(HardCases, TimeStep0Point1IsStable) {
  for (PhysicsLevel l : kNewtonian) {
    PhysicsSettings s;
    s.level = l;
    s.room_size_m = 10;
    World w(s);
    for (int k = 0; k < 3; ++k) w.add_body(crate({0, -4.5 + 1.2 * k, 0}, {0.5, 0.5, 0.5}, 1.0));
    for (int k = 0; k < 5; ++k) w.add_body(ball({-3 + 1.5 * k, 0, 2}, 0.5, 1.0));
    for (int k = 0; k < 100; ++k) w.step(0.1);  // 10 s
    for (BodyId i = 0; i < w.body_count(); ++i) {
      ASSERT_TRUE(is_finite(w.position(i))) << to_string(l);
      EXPECT_LE(std::fabs(w.position(i).y), 5.0) << to_string(l);
    }
    EXPECT_LT(w.max_penetration_m(), 0.05) << to_string(l);
    EXPECT_LT(w.kinetic_energy_j(), 1.0) << to_string(l);
  }
}

// 100,000 steps of elastic collisions in a closed 10 m box (no gravity, no friction, e = 1):
// PGS with Poisson restitution keeps energy exactly for isolated collisions; the drift comes
// from simultaneous multi-body collisions. Measured 4.5%; bound 6% of the start.
TEST(HardCases, ElasticBoxKeepsEnergyOver100kSteps) {
  PhysicsSettings s;
  s.level = PhysicsLevel::kVeryHigh;
  s.gravity_mps2 = {};
  s.bounce_threshold_mps = 0.0;
  s.room_size_m = 10;
  SphereRoomScene scene;
  scene.bodies = 20;
  scene.room_size_m = 10;
  scene.fill_height_fraction = 1.0;
  scene.max_speed_mps = 5;
  scene.material = {0.0, 0.0, 1.0};
  World w = make_sphere_room(scene, s);
  const double e0 = w.kinetic_energy_j();
  double worst = 0;
  std::uint64_t contacts = 0;
  for (int k = 0; k < 100000; ++k) {
    w.step(1.0 / 60);
    contacts += w.contact_count();
    if (k % 1000 == 999) worst = std::max(worst, std::fabs(w.kinetic_energy_j() - e0) / e0);
  }
  EXPECT_GT(contacts, 1000u);  // they did collide
  EXPECT_LT(worst, 0.06) << "relative energy drift";
}

// A block on a slope (a static box turned by theta), mu_s = 0.5 (26.6 deg), mu_k = 0.4 (21.8 deg).
struct Slope {
  World world;
  BodyId block;
  Vec3 downhill;
};
Slope make_slope(double theta, double uphill_offset, double v0) {
  PhysicsSettings s;
  s.level = PhysicsLevel::kVeryHigh;
  World w(s);
  const Quat q = Quat::from_axis_angle({0, 0, 1}, theta);
  const Vec3 centre{0, -30, 0};
  BodyDesc slope = crate(centre, {12, 0.5, 4}, 0.0, q);
  slope.material = {0.5, 0.4, 0.0};
  w.add_body(slope);
  const Vec3 up = q.rotate({0, 1, 0}), downhill = q.rotate({-1, 0, 0});
  BodyDesc block = crate(centre + up * 1.0 - downhill * uphill_offset, {0.5, 0.5, 0.5}, 1.0, q);
  block.material = {0.5, 0.4, 0.0};
  block.velocity_mps = downhill * v0;
  const BodyId id = w.add_body(block);
  return {std::move(w), id, downhill};
}

TEST(HardCases, BlockBelowFrictionAngleStays) {
  Slope s = make_slope(15 * kPi / 180, 5, 0);
  const Vec3 start = s.world.position(s.block);
  for (int k = 0; k < 180; ++k) s.world.step(1.0 / 60);
  EXPECT_LT(length(s.world.position(s.block) - start), 1e-3);  // 1 mm in 3 s
}

TEST(HardCases, BlockBelowFrictionAngleStopsAtAnalyticDistance) {
  const double theta = 15 * kPi / 180, v0 = 3;
  Slope s = make_slope(theta, 6, v0);
  const Vec3 start = s.world.position(s.block);
  for (int k = 0; k < 300; ++k) s.world.step(1.0 / 120);
  const double expected = v0 * v0 / (2 * kG * (0.4 * std::cos(theta) - std::sin(theta)));
  EXPECT_NEAR(dot(s.world.position(s.block) - start, s.downhill), expected, 0.03 * expected);  // 3%
  EXPECT_LT(length(s.world.velocity(s.block)), 1e-2);
}

TEST(HardCases, BlockAboveFrictionAngleSlidesAsTheAnalyticAcceleration) {
  const double theta = 35 * kPi / 180, t = 1.5;
  Slope s = make_slope(theta, 6, 0);
  const Vec3 start = s.world.position(s.block);
  for (int k = 0; k < 180; ++k) s.world.step(1.0 / 120);
  const double a = kG * (std::sin(theta) - 0.4 * std::cos(theta));
  EXPECT_NEAR(dot(s.world.position(s.block) - start, s.downhill), 0.5 * a * t * t, 0.03 * 0.5 * a * t * t);
  EXPECT_NEAR(dot(s.world.velocity(s.block), s.downhill), a * t, 0.03 * a * t);
}

}  // namespace
}  // namespace frameplan::sim::physics
