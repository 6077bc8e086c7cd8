// GPU physics (compute shaders) on its own and against the CPU World.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>

#include "frameplan/render/physics/gpu_world.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/physics/scenes.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::render::physics {
namespace {

namespace sph = sim::physics;
using sim::Vec3;

std::unique_ptr<Platform>& platform() {
  static std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  p->make_current();
  return p;
}

sph::BodyDesc sphere(const Vec3& p, const Vec3& v, double mass = 1.0, double r = 0.5) {
  sph::BodyDesc b;
  b.shape = sph::Shape::kSphere;
  b.radius_m = r;
  b.mass_kg = mass;
  b.position_m = p;
  b.velocity_mps = v;
  return b;
}

double mean_height(const std::vector<Vec3>& p) {
  double s = 0;
  for (const Vec3& x : p) s += x.y;
  return p.empty() ? 0.0 : s / static_cast<double>(p.size());
}

class GpuWorldLevels : public ::testing::TestWithParam<sph::PhysicsLevel> {};

// Resting contact: a sphere dropped from 4.5 m comes to rest on the floor, within the
// linear slop (5 mm) plus one sub-step of gravity sag, and stays there without jitter.
TEST_P(GpuWorldLevels, SphereFallingOntoTheFloorRests) {
  sph::PhysicsSettings s;
  s.level = GetParam();
  s.room_size_m = 10.0;
  GpuWorld w(*platform(), s, {sphere({0, 0, 0}, {0, 0, 0})});
  const double rest_y = -5.0 + 0.5;
  for (int k = 0; k < 180; ++k) w.step(1.0 / 60);  // 3 s
  double lo = 1e9, hi = -1e9, max_speed = 0;
  for (int k = 0; k < 60; ++k) {  // the 4th second
    w.step(1.0 / 60);
    const double y = w.positions()[0].y;
    lo = std::min(lo, y);
    hi = std::max(hi, y);
    max_speed = std::max(max_speed, length(w.velocities()[0]));
  }
  EXPECT_NEAR(lo, rest_y, 0.01);
  EXPECT_NEAR(hi, rest_y, 0.01);
  EXPECT_LT(hi - lo, 1e-3) << "jitter";
  if (GetParam() != sph::PhysicsLevel::kOff) {
    EXPECT_LT(max_speed, 0.05);
  }
  EXPECT_EQ(w.counters().steps, 240u);
  EXPECT_EQ(w.counters().substeps, 240u * static_cast<unsigned>(sph::plan_for(GetParam()).substeps));
}

INSTANTIATE_TEST_SUITE_P(Levels, GpuWorldLevels,
                         ::testing::Values(sph::PhysicsLevel::kOff, sph::PhysicsLevel::kLow, sph::PhysicsLevel::kHigh,
                                           sph::PhysicsLevel::kVeryHigh),
                         [](const auto& info) { return std::string(sph::to_string(info.param)); });

// Head-on elastic collision of masses 1 and 3 without gravity: momentum to 1e-5 relative
// and the 1-D elastic result to 1% (Newton restitution with e = 1 on a single contact).
TEST(GpuWorld, ElasticHeadOnCollisionConservesMomentumAndEnergy) {
  sph::PhysicsSettings s;
  s.gravity_mps2 = {0, 0, 0};
  s.room_size_m = 20.0;
  auto a = sphere({-3, 0, 0}, {2, 0, 0}, 1.0);
  auto b = sphere({3, 0, 0}, {-1, 0, 0}, 3.0);
  a.material = b.material = {0.0, 0.0, 1.0};
  GpuWorld w(*platform(), s, {a, b});
  const double p0 = 1.0 * 2 + 3.0 * -1, e0 = w.kinetic_energy_j();
  for (int k = 0; k < 120; ++k) w.step(1.0 / 60);
  const auto v = w.velocities();
  EXPECT_NEAR(1.0 * v[0].x + 3.0 * v[1].x, p0, 1e-5 * 3.5);
  EXPECT_NEAR(w.kinetic_energy_j(), e0, 0.01 * e0);
  // u1 = ((m1 - m2) v1 + 2 m2 v2) / (m1 + m2) = -2.5, u2 = ((m2 - m1) v2 + 2 m1 v1) / 4 = 0.5.
  EXPECT_NEAR(v[0].x, -2.5, 0.025);
  EXPECT_NEAR(v[1].x, 0.5, 0.005);
}

// Elastic collisions in a closed box (the CPU hard case's scene: 20 spheres, 10 m box, no
// gravity, no friction, e = 1, bounce threshold 0), 3000 steps (50 s): Newton restitution
// in a Jacobi sweep keeps isolated collisions exact; simultaneous ones and the Baumgarte
// push drift. The drift is chaotic (any rounding change picks other simultaneous
// collisions): scene seeds 1-6 measured 1.1-12.3% before boxes came to the GPU path and
// 2.1-8.9% after (seed 1: 8.9%); bound 10% of the start (the CPU's bound is 6%).
TEST(GpuWorld, ElasticCollisionsInAClosedBoxKeepTheirEnergy) {
  sph::SphereRoomScene scene;
  scene.bodies = 20;
  scene.room_size_m = 10.0;
  scene.fill_height_fraction = 1.0;
  scene.max_speed_mps = 5;
  scene.material = {0.0, 0.0, 1.0};
  sph::PhysicsSettings s;
  s.gravity_mps2 = {0, 0, 0};
  s.bounce_threshold_mps = 0.0;
  s.room_size_m = scene.room_size_m;
  GpuWorld w(*platform(), s, sph::sphere_room_bodies(scene));
  const double e0 = w.kinetic_energy_j();
  double worst = 0;
  std::size_t contacts = 0;
  for (int k = 0; k < 3000; ++k) {
    w.step(1.0 / 60);
    if (k % 100 == 99) {
      worst = std::max(worst, std::fabs(w.kinetic_energy_j() / e0 - 1.0));
      contacts += w.contact_count();
    }
  }
  std::cout << "[ gpu physics ] elastic box: worst relative energy drift " << worst << " over 50 s\n";
  EXPECT_GT(contacts, 0u);
  EXPECT_LT(worst, 0.10);
  EXPECT_EQ(w.overflowed_contacts(), 0u);
}

// The benchmark scene (125 spheres, 2 s at 60 Hz): GPU and CPU agree statistically.
TEST(GpuWorld, AgreesWithTheCpuWorldStatistically) {
  for (auto level : {sph::PhysicsLevel::kLow, sph::PhysicsLevel::kVeryHigh}) {
    sph::SphereRoomScene scene;
    scene.bodies = 125;
    scene.room_size_m = 20.0;
    sph::PhysicsSettings s;
    s.level = level;
    s.threads = 1;
    sph::World cpu = sph::make_sphere_room(scene, s);
    s.room_size_m = scene.room_size_m;
    GpuWorld gpu(*platform(), s, sph::sphere_room_bodies(scene));
    const double h0 = mean_height(gpu.positions());
    for (int k = 0; k < 120; ++k) {
      cpu.step(1.0 / 60);
      gpu.step(1.0 / 60);
    }
    std::vector<Vec3> cp(cpu.body_count());
    for (std::size_t i = 0; i < cp.size(); ++i) cp[i] = cpu.position(static_cast<sph::BodyId>(i));
    const auto gp = gpu.positions();
    const double hc = mean_height(cp), hg = mean_height(gp);
    const double ec = cpu.kinetic_energy_j(), eg = gpu.kinetic_energy_j();
    std::cout << "[ gpu physics ] " << sph::to_string(level) << ": mean height start " << h0 << " cpu " << hc
              << " gpu " << hg << "; kinetic energy cpu " << ec << " gpu " << eg << " J\n";
    // Both have fallen most of the way (start -5.6 m, floor -9.5 m) and agree to 5 cm.
    EXPECT_LT(hg, h0 - 0.5);
    EXPECT_NEAR(hg, hc, 0.05);
    // The energy left after 2 s (bouncing, e = 0.5) agrees to 25% of the CPU's or 1 J.
    EXPECT_NEAR(eg, ec, std::max(1.0, 0.25 * ec));
    for (const Vec3& p : gp) {
      for (int a = 0; a < 3; ++a) EXPECT_LE(std::fabs(p[a]), 10.0);
    }
  }
}

TEST(GpuWorld, SameSceneSameBits) {
  sph::SphereRoomScene scene;
  scene.bodies = 300;
  scene.room_size_m = 20.0;
  sph::PhysicsSettings s;
  s.room_size_m = scene.room_size_m;
  const auto bodies = sph::sphere_room_bodies(scene);
  GpuWorld a(*platform(), s, bodies), b(*platform(), s, bodies);
  for (int k = 0; k < 90; ++k) {
    a.step(1.0 / 60);
    b.step(1.0 / 60);
  }
  const auto pa = a.positions(), pb = b.positions();
  const auto va = a.velocities(), vb = b.velocities();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(pa[i][k], pb[i][k]) << "body " << i;
      ASSERT_EQ(va[i][k], vb[i][k]) << "body " << i;
    }
  }
  EXPECT_GT(a.contact_count(), 0u);
}

TEST(GpuWorld, NoBodiesAndBadInput) {
  sph::PhysicsSettings s;
  GpuWorld none(*platform(), s, {});
  none.step(1.0 / 60);
  EXPECT_EQ(none.body_count(), 0u);
  EXPECT_EQ(none.contact_count(), 0u);
  EXPECT_EQ(none.kinetic_energy_j(), 0.0);
  EXPECT_THROW(none.step(0.0), std::invalid_argument);
  EXPECT_THROW(none.step(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  sph::BodyDesc box = sphere({0, 0, 0}, {0, 0, 0});
  box.shape = sph::Shape::kBox;
  box.half_extents_m = {0.5, -0.5, 0.5};  // boxes are supported (gpu_box_test.cpp); bad ones are not
  EXPECT_THROW(GpuWorld(*platform(), s, {box}), std::invalid_argument);
  EXPECT_THROW(GpuWorld(*platform(), s, {sphere({0, 80, 0}, {0, 0, 0})}), std::invalid_argument);
  EXPECT_THROW(GpuWorld(*platform(), s, {sphere({0, 0, 0}, {0, 0, 0}, -1.0)}), std::invalid_argument);
  s.room_size_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(GpuWorld(*platform(), s, {}), std::invalid_argument);
}

// A static sphere holds a dynamic one resting on top of it.
TEST(GpuWorld, StaticSphereSupportsADynamicOne) {
  sph::PhysicsSettings s;
  s.room_size_m = 10.0;
  GpuWorld w(*platform(), s, {sphere({0, -4.5, 0}, {0, 0, 0}, 0.0), sphere({0, -3.0, 0}, {0, 0, 0})});
  for (int k = 0; k < 180; ++k) w.step(1.0 / 60);
  const auto p = w.positions();
  EXPECT_EQ(p[0].y, -4.5f);
  EXPECT_NEAR(p[1].y, -3.5, 0.01);
  EXPECT_NEAR(p[1].x, 0.0, 1e-3);
}

}  // namespace
}  // namespace frameplan::render::physics
