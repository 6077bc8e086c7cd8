// Physics levels, settings validation and bad input (thesis PH, T4.9).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "frameplan/sim/physics/settings.h"
#include "frameplan/sim/physics/world.h"

namespace frameplan::sim::physics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(PhysicsLevel, CatalogIdsRoundTrip) {
  for (PhysicsLevel l : {PhysicsLevel::kOff, PhysicsLevel::kLow, PhysicsLevel::kHigh, PhysicsLevel::kVeryHigh}) {
    EXPECT_EQ(parse_physics_level(to_string(l)), l);
  }
  const std::string msg = error_of([] { parse_physics_level("ultra"); });
  EXPECT_NE(msg.find("ultra"), std::string::npos) << msg;
  EXPECT_NE(msg.find("very_high"), std::string::npos) << msg;
}

// PH: low = 75% fewer, high = 25% fewer solver sweeps than very_high (exact ratios).
TEST(PhysicsLevel, SweepsAreQuarterAndThreeQuartersOfVeryHigh) {
  const int full = plan_for(PhysicsLevel::kVeryHigh).sweeps_per_step();
  EXPECT_EQ(4 * plan_for(PhysicsLevel::kLow).sweeps_per_step(), full);
  EXPECT_EQ(4 * plan_for(PhysicsLevel::kHigh).sweeps_per_step(), 3 * full);
  EXPECT_EQ(plan_for(PhysicsLevel::kOff).sweeps_per_step(), 0);
  EXPECT_FALSE(plan_for(PhysicsLevel::kOff).newtonian);
  EXPECT_TRUE(plan_for(PhysicsLevel::kVeryHigh).speculative_contacts);
  EXPECT_EQ(plan_for(PhysicsLevel::kVeryHigh).substeps, 2);  // finer sub-steps: the most accurate
  EXPECT_FALSE(plan_for(PhysicsLevel::kLow).speculative_contacts);
}

TEST(PhysicsSettings, DefaultsAreValid) { EXPECT_EQ(PhysicsSettings{}.validate(), ""); }

TEST(PhysicsSettings, NaNAndNegativeParametersRejectedWithTheirNames) {
  PhysicsSettings s;
  s.gravity_mps2.y = kNaN;
  s.room_size_m = -1;
  s.linear_slop_m = -0.1;
  s.threads = -2;
  const std::string msg = error_of([&] { World w(s); });
  EXPECT_NE(msg.find("gravity_mps2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("room_size_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("linear_slop_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("threads"), std::string::npos) << msg;
}

TEST(BodyDesc, NaNAndNegativeParametersRejectedWithTheirNames) {
  World w{PhysicsSettings{}};
  BodyDesc b;
  b.mass_kg = kNaN;
  b.radius_m = -1;
  b.material.restitution = 2;
  b.material.kinetic_friction = -0.5;
  const std::string msg = error_of([&] { w.add_body(b); });
  EXPECT_NE(msg.find("mass_kg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("radius_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("restitution"), std::string::npos) << msg;
  EXPECT_NE(msg.find("kinetic_friction"), std::string::npos) << msg;
  EXPECT_EQ(w.body_count(), 0u);

  BodyDesc box;
  box.shape = Shape::kBox;
  box.half_extents_m = {1, 0, 1};
  EXPECT_NE(error_of([&] { w.add_body(box); }).find("half_extents_m"), std::string::npos);
  BodyDesc outside;
  outside.position_m = {0, 80, 0};
  EXPECT_NE(error_of([&] { w.add_body(outside); }).find("outside the room"), std::string::npos);
  BodyDesc nan_velocity;
  nan_velocity.velocity_mps.x = kNaN;
  EXPECT_NE(error_of([&] { w.add_body(nan_velocity); }).find("velocity_mps"), std::string::npos);
}

TEST(World, StepRejectsNaNZeroAndNegativeTimeSteps) {
  World w{PhysicsSettings{}};
  w.add_body(BodyDesc{});
  for (double dt : {kNaN, 0.0, -0.01, std::numeric_limits<double>::infinity()}) {
    EXPECT_NE(error_of([&] { w.step(dt); }).find("dt must be finite and positive"), std::string::npos) << dt;
  }
  EXPECT_EQ(w.time_s(), 0.0);
}

}  // namespace
}  // namespace frameplan::sim::physics
