// What accuracy costs on the GPU paths: the physics rows of render/gpu_accuracy.h on
// both scenes, small (16 bodies instead of 125, in the default 100 m room for the default 1 s,
// so mostly falling: short of chaotic divergence, accuracy.h) so they are quick on llvmpipe.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "frameplan/render/gpu_accuracy.h"
#include "frameplan/render/platform.h"
#include "frameplan/sim/accuracy.h"

namespace frameplan::render {
namespace {

std::unique_ptr<Platform>& platform() {
  static std::unique_ptr<Platform> p = create_platform(PlatformKind::kOsmesa);
  p->make_current();
  return p;
}

sim::PhysicsAccuracyOptions small(sim::PhysicsAccuracyScene which) {
  sim::PhysicsAccuracyOptions o;
  o.which = which;
  o.scene.bodies = 16;
  o.box_scene.room = o.scene;
  return o;
}

void expect_rows(const std::vector<sim::AccuracyRow>& rows, const std::string& scene, bool boxes) {
  ASSERT_EQ(rows.size(), 4u);
  const char* levels[] = {"off", "low", "high", "very_high"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const sim::AccuracyRow& r = rows[i];
    EXPECT_EQ(r.level, levels[i]);
    EXPECT_EQ(r.scene, scene);
    EXPECT_EQ(r.steps, 60u);
    EXPECT_GT(r.time_per_step_s, 0.0);
    EXPECT_TRUE(std::isfinite(r.error) && r.error >= 0) << r.level;
    EXPECT_EQ(r.error, r.position_error_m);
    EXPECT_TRUE(std::isfinite(r.velocity_error_mps) && r.velocity_error_mps >= 0) << r.level;
    ASSERT_EQ(r.orientation_error_rad.has_value(), boxes) << r.level;
    if (boxes) {
      EXPECT_TRUE(std::isfinite(*r.orientation_error_rad) && *r.orientation_error_rad >= 0) << r.level;
    }
    std::cout << "[ gpu accuracy ] " << scene << " " << r.level << ": position " << r.position_error_m
              << " m, velocity " << r.velocity_error_mps << " m/s, orientation "
              << r.orientation_error_rad.value_or(-1) << " rad\n";
  }
}

TEST(GpuAccuracy, SphereRoomRowsForEveryLevel) {
  expect_rows(gpu_physics_accuracy(*platform(), small(sim::PhysicsAccuracyScene::kSphereRoom)), "sphere_room",
              false);
}

// Spheres and boxes: the GPU's very_high is closer to the CPU reference than its low in
// position (measured 0.15 m against 0.23 m). Not pinned in orientation: boxes that collide
// in flight leave the GPU's Jacobi solver turning differently from the CPU's sequential
// impulses at every level (measured 1.0-1.3 rad RMS over the 8 boxes, very_high 1.10, low
// 1.19; on the CPU very_high is 0.17 rad at 125 bodies), so that ordering is not one that
// must hold.
TEST(GpuAccuracy, BoxRoomRowsForEveryLevelVeryHighBelowLowInPosition) {
  const sim::PhysicsAccuracyOptions o = small(sim::PhysicsAccuracyScene::kBoxRoom);
  const sim::PhysicsState reference = sim::physics_reference(o);
  const auto rows = gpu_physics_accuracy(*platform(), o, &reference);
  expect_rows(rows, "box_room", true);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_LT(rows[3].position_error_m, rows[1].position_error_m);
}

TEST(GpuAccuracy, BadOptionsRejected) {
  sim::PhysicsAccuracyOptions o = small(sim::PhysicsAccuracyScene::kBoxRoom);
  o.box_scene.half_extents_m = {0.3, 0.3, -0.25};
  try {
    gpu_physics_accuracy(*platform(), o);
    ADD_FAILURE() << "negative half extents accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("half_extents_m"), std::string::npos) << e.what();
  }
  o = small(sim::PhysicsAccuracyScene::kBoxRoom);
  o.dt_s = 0;
  EXPECT_THROW(gpu_physics_accuracy(*platform(), o), std::invalid_argument);
  // A reference of another scene (8 bodies) does not fit the 16-body run.
  sim::PhysicsAccuracyOptions eight = small(sim::PhysicsAccuracyScene::kBoxRoom);
  eight.box_scene.room.bodies = 8;
  eight.duration_s = 0.1;
  const sim::PhysicsState other = sim::physics_reference(eight);
  EXPECT_THROW(gpu_physics_accuracy(*platform(), small(sim::PhysicsAccuracyScene::kBoxRoom), &other),
               std::invalid_argument);
}

}  // namespace
}  // namespace frameplan::render
