// GPU physics with oriented boxes: resting, falling against the CPU World, sphere
// against box, the separating-axis manifolds, the 1:10000 mass-ratio stack with and without
// shock propagation, determinism and bad input. Small scenes, OSMesa llvmpipe.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::render::physics {
namespace {

namespace sph = sim::physics;
using sim::Quat;
using sim::Vec3;

constexpr double kDt = 1.0 / 60;
constexpr double kPi = 3.14159265358979323846;

std::unique_ptr<Platform>& platform() {
  static std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  p->make_current();
  return p;
}

sph::BodyDesc box(const Vec3& p, const Vec3& he, double mass, const Quat& q = {}) {
  sph::BodyDesc b;
  b.shape = sph::Shape::kBox;
  b.half_extents_m = he;
  b.mass_kg = mass;
  b.position_m = p;
  b.orientation = q;
  return b;
}

sph::BodyDesc ball(const Vec3& p, double r, double mass) {
  sph::BodyDesc b;
  b.shape = sph::Shape::kSphere;
  b.radius_m = r;
  b.mass_kg = mass;
  b.position_m = p;
  return b;
}

// Angle between the body's y axis and the world's y axis (rad).
double tilt(const Quat& q) {
  const Vec3 up = q.rotate({0, 1, 0});
  return std::acos(std::clamp(up.y, -1.0, 1.0));
}

sph::World cpu_world(const sph::PhysicsSettings& s, const std::vector<sph::BodyDesc>& bodies) {
  sph::World w(s);
  for (const auto& b : bodies) w.add_body(b);
  return w;
}

// Spheres of the sphere-room scene, every second one a box of half extents (0.3, 0.3, 0.25)
// (bounding radius 0.49 < 0.5: no initial overlap) in a deterministic orientation: the boxes
// scene of the benchmarks and the accuracy rows (physics/scenes.h BoxRoomScene).
std::vector<sph::BodyDesc> mixed_room(int n, double room) {
  sph::BoxRoomScene scene;
  scene.room.bodies = n;
  scene.room.room_size_m = room;
  return sph::box_room_bodies(scene);
}

class GpuBoxLevels : public ::testing::TestWithParam<sph::PhysicsLevel> {};

// A unit box released 1 cm above the floor settles into the linear slop (5 mm; at low it
// sinks into it at 1.6 mm/s, measured, and is there after 4 s); after 5 s, for 3 s, it
// neither moves (speed + angular speed < 1e-4) nor drifts (1e-5 m) nor tips (1e-5 rad).
TEST_P(GpuBoxLevels, BoxRestsOnTheFloorWithoutJitter) {
  sph::PhysicsSettings s;
  s.level = GetParam();
  s.room_size_m = 10.0;
  GpuWorld w(*platform(), s, {box({0, -4.49, 0}, {0.5, 0.5, 0.5}, 1.0)});
  for (int k = 0; k < 300; ++k) w.step(kDt);
  const Vec3 at_1s = w.positions()[0];
  double max_speed = 0, max_drift = 0, max_tilt = 0;
  for (int k = 0; k < 180; ++k) {
    w.step(kDt);
    max_speed = std::max(max_speed, length(w.velocities()[0]) + length(w.angular_velocities()[0]));
    max_drift = std::max(max_drift, length(w.positions()[0] - at_1s));
    max_tilt = std::max(max_tilt, tilt(w.orientations()[0]));
  }
  std::cout << "[ gpu boxes ] resting box " << sph::to_string(GetParam()) << ": y " << at_1s.y << " speed "
            << max_speed << " drift " << max_drift << " tilt " << max_tilt << "\n";
  EXPECT_NEAR(at_1s.y, -4.5, 0.006);
  EXPECT_LT(max_speed, 1e-4);
  EXPECT_LT(max_drift, 1e-5);
  EXPECT_LT(max_tilt, 1e-5);
  EXPECT_EQ(w.overflowed_contacts(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Levels, GpuBoxLevels,
                         ::testing::Values(sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh,
                                           sph::PhysicsLevel::kVeryHigh),
                         [](const auto& info) { return std::string(sph::to_string(info.param)); });

// A box falling 2.5 m onto the floor, and one falling onto a static platform (a large static
// box), against the CPU World: in flight (0.5 s) within 1 mm; at rest (2 s) heights within
// 2 mm and positions within 2.5 cm: the GPU's symmetric Jacobi keeps x and z exactly, the
// CPU's sequential impulses let the boxes walk sideways while they bounce (measured up to
// 1.9 cm at low, 1 cm at very_high).
TEST(GpuBoxes, FallingBoxesMatchTheCpuWorld) {
  for (auto level : {sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh, sph::PhysicsLevel::kVeryHigh}) {
    sph::PhysicsSettings s;
    s.level = level;
    s.room_size_m = 10.0;
    s.threads = 1;
    const std::vector<sph::BodyDesc> bodies = {box({-2, -2.0, 0}, {0.5, 0.5, 0.5}, 1.0),
                                               box({2, -4.75, 0}, {1.0, 0.25, 1.0}, 0.0),
                                               box({2, -2.0, 0}, {0.5, 0.5, 0.5}, 2.0)};
    sph::World cpu = cpu_world(s, bodies);
    GpuWorld gpu(*platform(), s, bodies);
    double flight = 0, rest = 0, height = 0;
    for (int k = 1; k <= 120; ++k) {
      cpu.step(kDt);
      gpu.step(kDt);
      if (k != 30 && k != 120) continue;
      const auto p = gpu.positions();
      double worst = 0;
      for (sph::BodyId i : {0u, 2u}) {
        worst = std::max(worst, length(p[i] - cpu.position(i)));
        if (k == 120) height = std::max(height, std::fabs(p[i].y - cpu.position(i).y));
      }
      (k == 30 ? flight : rest) = worst;
    }
    const auto p = gpu.positions();
    std::cout << "[ gpu boxes ] falling boxes " << sph::to_string(level) << ": |gpu - cpu| in flight " << flight
              << " m, at rest " << rest << " m; at rest gpu (" << p[0].x << ", " << p[0].y << ", " << p[0].z
              << ") (" << p[2].x << ", " << p[2].y << ", " << p[2].z << ") cpu (" << cpu.position(0).x << ", "
              << cpu.position(0).y << ", " << cpu.position(0).z << ") (" << cpu.position(2).x << ", "
              << cpu.position(2).y << ", " << cpu.position(2).z << ")\n";
    EXPECT_LT(flight, 1e-3) << sph::to_string(level);
    EXPECT_LT(rest, 0.025) << sph::to_string(level);
    EXPECT_LT(height, 2e-3) << sph::to_string(level);
    EXPECT_NEAR(p[0].y, -4.5, 0.01);
    EXPECT_NEAR(p[2].y, -4.0, 0.01);
    EXPECT_EQ(p[1].y, -4.75f);  // static
  }
}

// Off: the kinematic rules on world-space bounding boxes, for a box falling onto the floor and
// one falling onto a static platform (the large list), as on the CPU: heights within 1 cm
// after 2 s (the rules leave up to one step of gravity sag, 2.7 mm).
TEST(GpuBoxes, AtOffBoxesFollowTheKinematicRules) {
  sph::PhysicsSettings s;
  s.level = sph::PhysicsLevel::kOff;
  s.room_size_m = 10.0;
  const std::vector<sph::BodyDesc> bodies = {box({-2, -2.0, 0}, {0.5, 0.5, 0.5}, 1.0),
                                             box({2, -4.75, 0}, {1.0, 0.25, 1.0}, 0.0),
                                             box({2, -2.0, 0}, {0.5, 0.5, 0.5}, 2.0)};
  sph::World cpu = cpu_world(s, bodies);
  GpuWorld gpu(*platform(), s, bodies);
  for (int k = 0; k < 120; ++k) {
    cpu.step(kDt);
    gpu.step(kDt);
  }
  const auto p = gpu.positions();
  std::cout << "[ gpu boxes ] off: heights gpu " << p[0].y << ", " << p[2].y << " cpu " << cpu.position(0).y << ", "
            << cpu.position(2).y << "\n";
  EXPECT_NEAR(p[0].y, cpu.position(0).y, 0.01);
  EXPECT_NEAR(p[2].y, cpu.position(2).y, 0.01);
  EXPECT_NEAR(p[0].y, -4.5, 0.01);
  EXPECT_NEAR(p[2].y, -4.0, 0.01);
  EXPECT_GT(gpu.contact_count(), 0u);
  EXPECT_TRUE(gpu.contacts().empty());
}

// A box released tilted by 20 degrees lands on an edge and tips onto its face, as on the CPU:
// both flat within 1e-3 rad and at the same height within 1 cm after 3 s.
TEST(GpuBoxes, TiltedBoxTipsOntoItsFaceLikeTheCpu) {
  sph::PhysicsSettings s;
  s.level = sph::PhysicsLevel::kHigh;
  s.room_size_m = 10.0;
  s.threads = 1;
  const std::vector<sph::BodyDesc> bodies = {
      box({0, -4.0, 0}, {0.5, 0.5, 0.5}, 1.0, Quat::from_axis_angle({0, 0, 1}, 20.0 * kPi / 180.0))};
  sph::World cpu = cpu_world(s, bodies);
  GpuWorld gpu(*platform(), s, bodies);
  for (int k = 0; k < 180; ++k) {
    cpu.step(kDt);
    gpu.step(kDt);
  }
  const Vec3 p = gpu.positions()[0];
  const double t = tilt(gpu.orientations()[0]);
  std::cout << "[ gpu boxes ] tilted box: gpu (" << p.x << ", " << p.y << ") tilt " << t << "; cpu ("
            << cpu.position(0).x << ", " << cpu.position(0).y << ") tilt " << tilt(cpu.orientation(0)) << "\n";
  // Tipping about the z axis leaves the box rotated by 0 or 90 degrees about it: both flat.
  auto flat = [](const Quat& q) {
    const double a = tilt(q);
    return std::min(a, std::fabs(a - 0.5 * kPi));
  };
  EXPECT_LT(flat(gpu.orientations()[0]), 1e-3);
  EXPECT_LT(flat(cpu.orientation(0)), 1e-3);
  EXPECT_NEAR(p.y, cpu.position(0).y, 0.01);
  EXPECT_NEAR(p.x, cpu.position(0).x, 0.05);
}

// A sphere dropped on a static box bounces with e = 0.5: the rebound speed over the impact
// speed within 0.05 of e, straight up (|x| < 1e-4 m), at most 1 cm into the box at the
// continuous levels and one step's travel (0.12 m) at low (discrete).
TEST(GpuBoxes, SphereBouncesOffABoxWithItsRestitution) {
  for (auto level : {sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh, sph::PhysicsLevel::kVeryHigh}) {
    sph::PhysicsSettings s;
    s.level = level;
    s.room_size_m = 10.0;
    sph::BodyDesc b = ball({0, 0, 0}, 0.25, 1.0);
    sph::BodyDesc table = box({0, -3, 0}, {1.0, 0.5, 1.0}, 0.0);
    b.material.restitution = table.material.restitution = 0.5;
    GpuWorld w(*platform(), s, {table, b});
    double impact = 0, rebound = 0;
    double prev = 0;
    for (int k = 0; k < 90 && rebound == 0; ++k) {
      w.step(kDt);
      const double vy = w.velocities()[1].y;
      if (prev < 0 && vy > 0) {
        impact = -prev;
        rebound = vy;
      }
      prev = vy;
    }
    std::cout << "[ gpu boxes ] sphere on box " << sph::to_string(level) << ": impact " << impact << " rebound "
              << rebound << " m/s\n";
    ASSERT_GT(impact, 5.0) << sph::to_string(level);
    EXPECT_NEAR(rebound / impact, 0.5, 0.05) << sph::to_string(level);
    EXPECT_LT(std::fabs(w.positions()[1].x), 1e-4);
    const double depth = level == sph::PhysicsLevel::kLow ? 0.12 : 0.01;
    EXPECT_GT(w.positions()[1].y, -2.5 + 0.25 - depth);
  }
}

// Without gravity or friction, a sphere (1 kg, 2 m/s) hits the middle of a box's face (1 kg)
// with e = 1: they exchange velocities (2%), momentum is kept (1e-4), the box does not spin.
TEST(GpuBoxes, SphereHitsABoxHeadOn) {
  sph::PhysicsSettings s;
  s.gravity_mps2 = {};
  s.room_size_m = 20.0;
  sph::BodyDesc b = ball({-3, 0, 0}, 0.5, 1.0);
  b.velocity_mps = {2, 0, 0};
  sph::BodyDesc c = box({1, 0, 0}, {0.5, 0.5, 0.5}, 1.0);
  b.material = c.material = {0.0, 0.0, 1.0};
  GpuWorld w(*platform(), s, {b, c});
  for (int k = 0; k < 120; ++k) w.step(kDt);
  const auto v = w.velocities();
  EXPECT_NEAR(v[0].x + v[1].x, 2.0, 1e-4);
  EXPECT_NEAR(v[0].x, 0.0, 0.04);
  EXPECT_NEAR(v[1].x, 2.0, 0.04);
  EXPECT_LT(length(w.angular_velocities()[1]), 1e-4);
}

// The contacts of one sub-step (no gravity, at rest, so they are those of the start).
std::vector<GpuContact> contacts_of(const std::vector<sph::BodyDesc>& bodies) {
  sph::PhysicsSettings s;
  s.gravity_mps2 = {};
  s.room_size_m = 20.0;
  s.level = sph::PhysicsLevel::kLow;
  GpuWorld w(*platform(), s, bodies);
  w.step(kDt);
  return w.contacts();
}

void expect_normal(const GpuContact& c, const Vec3& n, double sep) {
  EXPECT_NEAR(c.normal.x, n.x, 1e-5);
  EXPECT_NEAR(c.normal.y, n.y, 1e-5);
  EXPECT_NEAR(c.normal.z, n.z, 1e-5);
  EXPECT_NEAR(c.separation_m, sep, 1e-4);
}

// Face-face: B 0.1 m into A's top face: four points on A's face, normal +y, depth 0.1.
TEST(GpuBoxes, SeparatingAxesFaceFace) {
  const auto c = contacts_of({box({0, 0, 0}, {0.5, 0.5, 0.5}, 1.0), box({0.2, 0.9, 0.1}, {0.5, 0.5, 0.5}, 1.0)});
  ASSERT_EQ(c.size(), 4u);
  for (const GpuContact& k : c) {
    EXPECT_EQ(k.body_a, 0u);
    EXPECT_EQ(k.body_b, 1);
    expect_normal(k, {0, 1, 0}, -0.1);
    EXPECT_NEAR(k.offset_a_m.y, 0.45, 1e-4);  // midway between the surfaces
    EXPECT_GE(k.offset_a_m.x, -0.3 - 1e-4);
    EXPECT_LE(k.offset_a_m.x, 0.5 + 1e-4);
  }
}

// Face-face with B turned 45 degrees about y: the clipped face has 8 corners, 4 are kept.
TEST(GpuBoxes, SeparatingAxesFaceFaceClippedToFourPoints) {
  const auto c = contacts_of({box({0, 0, 0}, {0.5, 0.5, 0.5}, 1.0),
                              box({0, 0.95, 0}, {0.5, 0.5, 0.5}, 1.0, Quat::from_axis_angle({0, 1, 0}, kPi / 4))});
  ASSERT_EQ(c.size(), 4u);
  for (const GpuContact& k : c) expect_normal(k, {0, 1, 0}, -0.05);
}

// Edge-edge: A turned 45 degrees about x (top edge along x at y = 0.707), B turned 45 degrees
// about z (bottom edge along z), 0.05 m into each other: one point at the crossing, normal +y.
TEST(GpuBoxes, SeparatingAxesEdgeEdge) {
  const double r2 = std::sqrt(2.0);
  const auto c = contacts_of({box({0, 0, 0}, {0.5, 0.5, 0.5}, 1.0, Quat::from_axis_angle({1, 0, 0}, kPi / 4)),
                              box({0, r2 - 0.05, 0}, {0.5, 0.5, 0.5}, 1.0, Quat::from_axis_angle({0, 0, 1}, kPi / 4))});
  ASSERT_EQ(c.size(), 1u);
  expect_normal(c[0], {0, 1, 0}, -0.05);
  EXPECT_NEAR(c[0].offset_a_m.x, 0.0, 1e-4);
  EXPECT_NEAR(c[0].offset_a_m.y, 0.5 * r2 - 0.025, 1e-4);
  EXPECT_NEAR(c[0].offset_a_m.z, 0.0, 1e-4);
}

// Sphere-box and box-floor: normal from the first body, the room's floor (face 2) as -1 - 2.
TEST(GpuBoxes, SphereBoxAndBoxWallContacts) {
  const auto sb = contacts_of({ball({0.1, 0.9, 0}, 0.5, 1.0), box({0, 0, 0}, {0.5, 0.5, 0.5}, 1.0)});
  ASSERT_EQ(sb.size(), 1u);
  EXPECT_EQ(sb[0].body_a, 0u);
  expect_normal(sb[0], {0, -1, 0}, -0.1);
  const auto wall = contacts_of({box({3, -9.52, 0}, {0.5, 0.5, 0.5}, 1.0)});
  ASSERT_EQ(wall.size(), 4u);
  for (const GpuContact& k : wall) {
    EXPECT_EQ(k.body_b, -1 - 2);
    expect_normal(k, {0, -1, 0}, -0.02);
  }
}

struct StackResult {
  double heavy_sink = 0, light_sink = 0, drift = 0, tilt = 0, speed = 0, deepest = 0;
};

// The CPU hard case (tests/sim/hard_cases_test.cpp): 1 kg box on the floor, 10000 kg box on
// it, 10 s at 60 Hz.
StackResult mass_ratio_stack(sph::PhysicsLevel level, bool shock) {
  sph::PhysicsSettings s;
  s.level = level;
  GpuWorldOptions o;
  o.shock_propagation = shock;
  GpuWorld w(*platform(), s, {box({0, -49.5, 0}, {0.5, 0.5, 0.5}, 1.0), box({0, -48.5, 0}, {0.5, 0.5, 0.5}, 10000.0)},
             o);
  for (int k = 0; k < 600; ++k) w.step(kDt);
  const auto p = w.positions();
  StackResult r;
  r.light_sink = -49.5 - p[0].y;
  r.heavy_sink = -48.5 - p[1].y;
  r.drift = std::fabs(p[1].x) + std::fabs(p[1].z);
  r.tilt = tilt(w.orientations()[1]);
  r.speed = length(w.velocities()[1]);
  for (const GpuContact& c : w.contacts()) r.deepest = std::max(r.deepest, -c.separation_m);
  std::cout << "[ gpu boxes ] 1:10000 stack " << sph::to_string(level) << (shock ? " shock" : " no shock")
            << ": heavy sink " << r.heavy_sink << " light sink " << r.light_sink << " deepest " << r.deepest
            << " drift " << r.drift << " tilt " << r.tilt << " speed " << r.speed << "\n";
  return r;
}

// With shock propagation the stack stands at high and very_high within the CPU test's bounds
// (measured: heavy box sinks 5.1 mm at high, 9.7 mm at very_high; no drift, tilt or motion).
TEST(GpuBoxes, MassRatio1To10000StackStands) {
  for (auto level : {sph::PhysicsLevel::kHigh, sph::PhysicsLevel::kVeryHigh}) {
    const StackResult r = mass_ratio_stack(level, true);
    EXPECT_LT(r.heavy_sink, 0.015) << sph::to_string(level);
    EXPECT_LT(r.light_sink, 0.01) << sph::to_string(level);
    EXPECT_LT(r.deepest, 0.01) << sph::to_string(level);
    EXPECT_LT(r.drift, 5e-3) << sph::to_string(level);
    EXPECT_LT(r.tilt, 5e-3) << sph::to_string(level);
    EXPECT_LT(r.speed, 1e-2) << sph::to_string(level);
  }
}

// Without shock propagation the same stack does not stand: the heavy box sinks through the
// light one (measured at high: 1.0 m, the light box pressed 0.5 m into the floor), far past
// the bounds above, so the test above is meaningful.
TEST(GpuBoxes, MassRatioStackSinksWithoutShockPropagation) {
  const StackResult r = mass_ratio_stack(sph::PhysicsLevel::kHigh, false);
  EXPECT_GT(r.heavy_sink, 0.1);
  EXPECT_GT(r.deepest, 0.1);
}

// Low (4 iterations, 2 of them shock sweeps): it stands too, but deeper: measured heavy sink
// 16.6 mm (light 6.1 mm, deepest point 10.5 mm), pinned at 2.5 cm; no drift or tilt.
TEST(GpuBoxes, MassRatioStackAtLow) {
  const StackResult r = mass_ratio_stack(sph::PhysicsLevel::kLow, true);
  EXPECT_LT(r.heavy_sink, 0.025);
  EXPECT_LT(r.light_sink, 0.01);
  EXPECT_LT(r.deepest, 0.015);
  EXPECT_LT(r.drift, 5e-3);
  EXPECT_LT(r.tilt, 5e-3);
  EXPECT_LT(r.speed, 1e-2);
}

// Boxes and spheres, two worlds, the same bits after 1.5 s.
TEST(GpuBoxes, SameSceneSameBits) {
  sph::PhysicsSettings s;
  s.room_size_m = 12.0;
  const auto bodies = mixed_room(120, s.room_size_m);
  GpuWorld a(*platform(), s, bodies), b(*platform(), s, bodies);
  for (int k = 0; k < 90; ++k) {
    a.step(kDt);
    b.step(kDt);
  }
  const auto pa = a.positions(), pb = b.positions();
  const auto va = a.angular_velocities(), vb = b.angular_velocities();
  const auto qa = a.orientations(), qb = b.orientations();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(pa[i][k], pb[i][k]) << "body " << i;
      ASSERT_EQ(va[i][k], vb[i][k]) << "body " << i;
    }
    ASSERT_EQ(qa[i].w, qb[i].w) << "body " << i;
    ASSERT_EQ(qa[i].x, qb[i].x) << "body " << i;
  }
  EXPECT_GT(a.contact_count(), 0u);
  EXPECT_EQ(a.overflowed_contacts(), 0u);
  for (const Vec3& p : pa) {
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::fabs(p[k]), 6.0);
  }
}


// Zero gravity: a sphere (1 kg, r 0.25 m, 2 m/s into the face, 3 m/s along it) hits a cube
// (1 kg, half extent 0.5 m) 0.3 m off the face's centre, 1 mm deep, e = 0.5, mu_k = 0.4. One
// contact point, sliding all through the compression: by Poisson's hypothesis (the CPU's
// semantics) the impulse is P = j (n - mu t) + e j n, j the compression impulse that stops the
// closing, w' = w + I^-1 (r x P) on each body. The GPU (every level) and the CPU World match it
// within 1% of the speed plus 1e-3, 3 steps after the impact. Before the fix the GPU solved the
// rebound as a target -e vn0 in the sweeps, so friction braked the rebound too: cube -0.83 rad/s
// (60% of -1.38), sphere 5.49 (3.66).
TEST(GpuBoxes, OffCentreSlidingImpactMatchesTheImpulseResponse) {
  const double ms = 1.0, rs = 0.25, mb = 1.0, he = 0.5, e = 0.5, mu = 0.4, depth = 0.001, off = 0.3;
  const Vec3 v0{2.0, -3.0, 0.0};
  // Analytic response at the contact point midway between the surfaces.
  const Vec3 n{1, 0, 0};
  const Vec3 ra{rs - 0.5 * depth, 0, 0}, rb{-he + 0.5 * depth, off, 0};
  const double inv_is = 1.0 / (0.4 * ms * rs * rs), inv_ib = 1.0 / (mb * (he * he + he * he) / 3.0);
  auto response = [&](const Vec3& p) {  // change of the relative contact velocity for impulse p on the cube
    return p * (1.0 / ms + 1.0 / mb) + cross(cross(ra, p) * inv_is, ra) + cross(cross(rb, p) * inv_ib, rb);
  };
  const Vec3 u0 = Vec3{} - v0;  // cube at rest
  const Vec3 t = normalized(u0 - n * dot(u0, n));
  const Vec3 dir = n - t * mu;
  const double j = -dot(u0, n) / dot(response(dir), n);
  ASSERT_GT(dot(u0 + response(dir * j), t), 0.0) << "still sliding when the compression ends";
  const Vec3 p = dir * j + n * (e * j);
  const Vec3 wb = cross(rb, p) * inv_ib, ws = cross(ra, p) * (-inv_is);
  const Vec3 vb = p * (1.0 / mb), vs = v0 - p * (1.0 / ms);
  std::cout << "[ gpu boxes ] analytic: cube w " << wb.z << " rad/s v " << vb.x << " " << vb.y << ", sphere w "
            << ws.z << " rad/s\n";

  sph::BodyDesc ball_desc = ball({-he - rs + depth, off, 0}, rs, ms);
  ball_desc.velocity_mps = v0;
  sph::BodyDesc cube = box({0, 0, 0}, {he, he, he}, mb);
  ball_desc.material = cube.material = {0.6, mu, e};
  auto expect_near = [](const Vec3& got, const Vec3& want, const std::string& what) {
    const double tol = 0.01 * length(want) + 1e-3;
    EXPECT_LT(length(got - want), tol) << what << ": " << got.x << " " << got.y << " " << got.z << " want "
                                       << want.x << " " << want.y << " " << want.z;
  };
  for (auto level : {sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh, sph::PhysicsLevel::kVeryHigh}) {
    sph::PhysicsSettings s;
    s.level = level;
    s.gravity_mps2 = {};
    s.room_size_m = 20.0;
    GpuWorld g(*platform(), s, {ball_desc, cube});
    sph::World c = cpu_world(s, {ball_desc, cube});
    for (int k = 0; k < 3; ++k) {  // 50 ms: the impact is over, the bodies are apart
      g.step(kDt);
      c.step(kDt);
    }
    const std::string name(sph::to_string(level));
    const auto w = g.angular_velocities();
    const auto v = g.velocities();
    std::cout << "[ gpu boxes ] " << name << ": cube w gpu " << w[1].z << " cpu " << c.angular_velocity(1).z
              << " rad/s, sphere w gpu " << w[0].z << " cpu " << c.angular_velocity(0).z << "\n";
    expect_near(w[1], wb, name + " gpu cube w");
    expect_near(w[0], ws, name + " gpu sphere w");
    expect_near(v[1], vb, name + " gpu cube v");
    expect_near(v[0], vs, name + " gpu sphere v");
    expect_near(c.angular_velocity(1), wb, name + " cpu cube w");
    expect_near(c.angular_velocity(0), ws, name + " cpu sphere w");
  }
}

TEST(GpuBoxes, RejectsInvalidBoxes) {
  sph::PhysicsSettings s;
  s.room_size_m = 10.0;
  for (const Vec3& he : {Vec3{std::numeric_limits<double>::quiet_NaN(), 0.5, 0.5}, Vec3{0.5, -0.1, 0.5},
                         Vec3{0.5, 0.5, 0.0}}) {
    try {
      GpuWorld w(*platform(), s, {ball({0, 0, 0}, 0.5, 1.0), box({2, 0, 0}, he, 1.0)});
      ADD_FAILURE() << "accepted half extents " << he.x << " " << he.y << " " << he.z;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("gpu physics body 1"), std::string::npos) << what;
      EXPECT_NE(what.find("half_extents_m must be finite and positive"), std::string::npos) << what;
    }
  }
  sph::BodyDesc q = box({0, 0, 0}, {0.5, 0.5, 0.5}, 1.0, Quat{0, 0, 0, 0});
  EXPECT_THROW(GpuWorld(*platform(), s, {q}), std::invalid_argument);
  EXPECT_THROW(GpuWorld(*platform(), s, {box({0, 7, 0}, {0.5, 0.5, 0.5}, 1.0)}), std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render::physics
