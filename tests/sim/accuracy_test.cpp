// What accuracy costs: the rows `frameplan accuracy` prints.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "frameplan/sim/accuracy.h"
#include "frameplan/sim/physics/scenes.h"

namespace frameplan::sim {
namespace {

TEST(Accuracy, PhysicsRowsPerLevelWithErrorsAgainstTheFineReference) {
  PhysicsAccuracyOptions o;  // 125 spheres in the 100 m room, 1 s at 60 Hz
  const auto rows = physics_accuracy(o);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].level, "off");
  EXPECT_EQ(rows[3].level, "very_high");
  for (const AccuracyRow& r : rows) {
    EXPECT_EQ(r.steps, 60u);
    EXPECT_GT(r.time_per_step_s, 0.0);
    EXPECT_GE(r.error, 0.0);
    EXPECT_FALSE(r.error_measure.empty());
  }
  // More calculation, less error: very_high < high, low < off; very_high below 5 cm.
  EXPECT_LT(rows[3].error, rows[2].error);
  EXPECT_LT(rows[3].error, rows[1].error);
  EXPECT_LT(rows[1].error, rows[0].error);
  EXPECT_LT(rows[3].error, 0.05);
}

TEST(Accuracy, ParticleRowsPerLevelCoverageErrorFallsWithLevel) {
  ParticleAccuracyOptions o;
  const auto rows = particles_accuracy(o);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].level, "low");
  EXPECT_EQ(rows[3].level, "very_high");
  for (const AccuracyRow& r : rows) {
    EXPECT_LT(r.position_error_m, 1e-3) << r.level;  // exact integrator: float rounding only
    EXPECT_LT(r.velocity_error_mps, 1e-3) << r.level;
  }
  EXPECT_GT(rows[0].error, rows[1].error);
  EXPECT_GT(rows[1].error, rows[2].error);
  EXPECT_GT(rows[2].error, rows[3].error);  // very_high: the noise floor of two independent draws
  EXPECT_LT(rows[3].error, 0.3);
}

TEST(Accuracy, BadOptionsRejected) {
  PhysicsAccuracyOptions p;
  p.dt_s = -1;
  EXPECT_THROW(physics_accuracy(p), std::invalid_argument);
  ParticleAccuracyOptions q;
  q.duration_s = 0;
  EXPECT_THROW(particles_accuracy(q), std::invalid_argument);
}

// What the message says, for each way the box-room options can be wrong.
std::string box_options_error(const PhysicsAccuracyOptions& o) {
  try {
    physics_accuracy(o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Accuracy, BadBoxRoomOptionsRejectedWithAClearMessage) {
  PhysicsAccuracyOptions o = box_room_accuracy_options();
  o.box_scene.half_extents_m = {0.4, 0.4, 0.4};  // |h| = 0.69 m > the 0.5 m spheres they replace
  EXPECT_NE(box_options_error(o).find("bounding radius"), std::string::npos) << box_options_error(o);
  o = box_room_accuracy_options();
  o.box_scene.half_extents_m = {0.3, NAN, 0.25};
  EXPECT_NE(box_options_error(o).find("half_extents_m must be finite and positive"), std::string::npos);
  o = box_room_accuracy_options();
  o.box_scene.box_every = 0;
  EXPECT_NE(box_options_error(o).find("box_every must be >= 1"), std::string::npos);
  o = box_room_accuracy_options();
  o.box_scene.room.bodies = -3;
  EXPECT_NE(box_options_error(o).find("bodies must be >= 0"), std::string::npos);
  o = box_room_accuracy_options();
  o.duration_s = NAN;
  EXPECT_NE(box_options_error(o).find("duration_s must be finite and positive"), std::string::npos);
  o = box_room_accuracy_options();
  o.threads = -1;
  EXPECT_NE(box_options_error(o).find("threads"), std::string::npos);

  EXPECT_EQ(parse_physics_accuracy_scene("box_room"), PhysicsAccuracyScene::kBoxRoom);
  EXPECT_EQ(parse_physics_accuracy_scene("sphere_room"), PhysicsAccuracyScene::kSphereRoom);
  try {
    parse_physics_accuracy_scene("boxes");
    ADD_FAILURE() << "\"boxes\" accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected sphere_room or box_room"), std::string::npos) << e.what();
  }
  PhysicsState two, three;
  two.positions_m.resize(2);
  three.positions_m.resize(3);
  EXPECT_THROW(physics_error(two, three), std::invalid_argument);
}

// The box room: the sphere room's bodies, every second one a box in the benchmarks' fixed
// orientations; the same options give the same bodies.
TEST(Accuracy, BoxRoomSceneIsTheSphereRoomWithEverySecondBodyABox) {
  physics::BoxRoomScene scene;
  const auto spheres = physics::sphere_room_bodies(scene.room);
  const auto bodies = physics::box_room_bodies(scene);
  ASSERT_EQ(bodies.size(), 125u);
  int boxes = 0;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    EXPECT_EQ(bodies[i].position_m.x, spheres[i].position_m.x);
    EXPECT_EQ(bodies[i].velocity_mps.y, spheres[i].velocity_mps.y);
    EXPECT_EQ(bodies[i].shape, i % 2 == 0 ? physics::Shape::kBox : physics::Shape::kSphere);
    if (bodies[i].shape == physics::Shape::kBox) {
      ++boxes;
      EXPECT_LE(length(bodies[i].half_extents_m), scene.room.radius_m);
    }
  }
  EXPECT_EQ(boxes, 63);
  EXPECT_EQ(physics::box_room_bodies(scene)[40].orientation.x, bodies[40].orientation.x);
  // Orientations spread: box 2 and box 4 differ by more than 0.5 rad.
  EXPECT_GT(orientation_angle_rad(bodies[2].orientation, bodies[4].orientation), 0.5);
}

TEST(Accuracy, OrientationAngleIsTheRotationBetweenTwoOrientations) {
  const Quat a = Quat::from_axis_angle({1, 2, 3}, 0.7);
  EXPECT_EQ(orientation_angle_rad(a, a), 0.0);
  EXPECT_EQ(orientation_angle_rad(a, Quat{-a.w, -a.x, -a.y, -a.z}), 0.0);  // the same rotation
  // b = a then 0.25 rad about z: 0.25 rad apart, to 1e-12.
  const Quat r = Quat::from_axis_angle({0, 0, 1}, 0.25);
  const Quat b{a.w * r.w - a.x * r.x - a.y * r.y - a.z * r.z, a.w * r.x + a.x * r.w + a.y * r.z - a.z * r.y,
               a.w * r.y - a.x * r.z + a.y * r.w + a.z * r.x, a.w * r.z + a.x * r.y - a.y * r.x + a.z * r.w};
  EXPECT_NEAR(orientation_angle_rad(a, b), 0.25, 1e-12);
  EXPECT_NEAR(orientation_angle_rad(Quat{}, Quat::from_axis_angle({0, 1, 0}, 3.0)), 3.0, 1e-12);
  EXPECT_NEAR(orientation_angle_rad(Quat{}, Quat::from_axis_angle({0, 1, 0}, 1e-9)), 1e-9, 1e-20);
}

// The reference measured against itself: a second run of very_high at dt/16, on one thread,
// gives the same bits (the World is deterministic across thread counts, world_test.cpp), so
// its self-error is 0, not merely small.
TEST(Accuracy, ReferenceSelfErrorIsZero) {
  PhysicsAccuracyOptions o = box_room_accuracy_options();
  o.duration_s = 0.5;
  const PhysicsState a = physics_reference(o);
  o.threads = 1;
  const PhysicsState b = physics_reference(o);
  const AccuracyRow self = physics_error(b, a);
  EXPECT_EQ(self.position_error_m, 0.0);
  EXPECT_EQ(self.velocity_error_mps, 0.0);
  ASSERT_TRUE(self.orientation_error_rad.has_value());
  EXPECT_EQ(*self.orientation_error_rad, 0.0);
}

// How far a reference run drifts from one whose boxes start lower by `nudge`: the duration is
// short enough when a perturbation does not grow (no chaotic divergence), so the levels'
// errors measure integration and contact error. Measured after the default 1 s (28 of the 125
// bodies have touched the floor, a wall or each other by then): 1e-9 m gives 7.5e-10 m RMS
// position and 3.4e-9 rad; 1e-3 m gives 0.94 mm and 4.8e-3 rad, against low's 0.14 m. At 2 s
// 1e-9 m has grown to 1.8e-7 m and 1e-3 m to 8 mm. Bounds: growth below 10x in position.
TEST(Accuracy, BoxRoomDurationIsShortOfChaoticDivergence) {
  const PhysicsAccuracyOptions o = box_room_accuracy_options();
  const PhysicsState reference = physics_reference(o);
  auto nudged = [&](double nudge) {
    physics::PhysicsSettings s;
    s.level = physics::PhysicsLevel::kVeryHigh;
    s.room_size_m = o.room_size_m();
    std::vector<physics::BodyDesc> bodies = o.bodies();
    for (auto& b : bodies) {
      if (b.shape == physics::Shape::kBox) b.position_m.y -= nudge;
    }
    physics::World w(s);
    for (const auto& b : bodies) w.add_body(b);
    for (int k = 0; k < 60 * 16; ++k) w.step(o.dt_s / 16);
    const AccuracyRow d = physics_error(physics_state(w, bodies), reference);
    std::cout << "[ accuracy ] box room, boxes nudged " << nudge << " m: after 1 s position " << d.position_error_m
              << " m, velocity " << d.velocity_error_mps << " m/s, orientation " << *d.orientation_error_rad
              << " rad\n";
    return d;
  };
  const AccuracyRow tiny = nudged(1e-9);
  EXPECT_LT(tiny.position_error_m, 1e-8);
  EXPECT_LT(*tiny.orientation_error_rad, 1e-7);
  const AccuracyRow mm = nudged(1e-3);
  EXPECT_LT(mm.position_error_m, 1e-2);
  EXPECT_LT(*mm.orientation_error_rad, 0.05);
}

// Spheres and boxes: rows for every level, finite and non-negative errors (position,
// velocity, and orientation over the 63 boxes), and very_high below low in position and
// orientation (more sub-steps and iterations, the same reference method).
TEST(Accuracy, BoxRoomRowsPerLevelVeryHighBelowLow) {
  const auto rows = physics_accuracy(box_room_accuracy_options());
  ASSERT_EQ(rows.size(), 4u);
  const char* levels[] = {"off", "low", "high", "very_high"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const AccuracyRow& r = rows[i];
    EXPECT_EQ(r.level, levels[i]);
    EXPECT_EQ(r.scene, "box_room");
    EXPECT_EQ(r.steps, 60u);
    EXPECT_GT(r.time_per_step_s, 0.0);
    EXPECT_TRUE(std::isfinite(r.error) && r.error >= 0) << r.level;
    EXPECT_TRUE(std::isfinite(r.velocity_error_mps) && r.velocity_error_mps >= 0) << r.level;
    ASSERT_TRUE(r.orientation_error_rad.has_value()) << r.level;
    EXPECT_TRUE(std::isfinite(*r.orientation_error_rad) && *r.orientation_error_rad >= 0) << r.level;
    std::cout << "[ accuracy ] box room " << r.level << ": position " << r.position_error_m << " m, velocity "
              << r.velocity_error_mps << " m/s, orientation " << *r.orientation_error_rad << " rad\n";
  }
  EXPECT_LT(rows[3].position_error_m, rows[1].position_error_m);
  EXPECT_LT(*rows[3].orientation_error_rad, *rows[1].orientation_error_rad);
  // very_high measured 0.089 m (mostly symplectic Euler's g h t / 2 in free fall, accuracy.h).
  EXPECT_LT(rows[3].position_error_m, 0.12);
}

TEST(Accuracy, SphereRoomRowsHaveNoOrientationError) {
  PhysicsAccuracyOptions o;
  o.duration_s = 0.25;
  for (const AccuracyRow& r : physics_accuracy(o)) {
    EXPECT_EQ(r.scene, "sphere_room");
    EXPECT_FALSE(r.orientation_error_rad.has_value()) << r.level;
  }
}

}  // namespace
}  // namespace frameplan::sim
