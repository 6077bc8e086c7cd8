// What accuracy costs (issue 5): the rows `frameplan accuracy` prints.
#include <gtest/gtest.h>

#include <stdexcept>

#include "frameplan/sim/accuracy.h"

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

}  // namespace
}  // namespace frameplan::sim
