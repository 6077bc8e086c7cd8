// The thesis's count thresholds re-derived from measurements (validate/thresholds.h).
#include <gtest/gtest.h>

#include "frameplan/validate/thresholds.h"
#include "report_synthetic.h"

namespace frameplan::validate {
namespace {

using testing::measurements_of;
using testing::ms_for_fps;
using testing::Row;

const CountThreshold& row(const std::vector<CountThreshold>& rows, const std::string& variant) {
  for (const CountThreshold& t : rows) {
    if (t.variant == variant) return t;
  }
  throw std::out_of_range(variant);
}

TEST(CountThresholds, LargestCountStillWithinTheBudgetEverySmallerOneToo) {
  // illumination.high at 60 FPS budget: 90, 70, 61 FPS, then 50, then 65 again (a noisy
  // bump after the drop does not extend the range).
  std::vector<Row> rows;
  const std::pair<int, double> fps[] = {{4, 90}, {8, 70}, {16, 61}, {25, 50}, {35, 65}};
  for (const auto& [lights, f] : fps) {
    Row r;
    r.variant = "illumination.high";
    r.mesh = "car";
    r.dynamic_lights = lights;
    r.frame_ms = ms_for_fps(f);
    rows.push_back(r);
  }
  Row low;  // a shading.high that never meets 60 FPS
  low.variant = "shading.high";
  low.mesh = "car";
  low.dynamic_lights = 1;
  low.frame_ms = ms_for_fps(40);
  rows.push_back(low);
  Row physics;  // one step of 2 ms at 125 objects: within the 16.7 ms budget
  physics.variant = "physics.cpu.high";
  physics.objects = 125;
  physics.frame_ms = 2.0;
  rows.push_back(physics);
  const std::vector<CountThreshold> t = count_thresholds(measurements_of(rows));
  EXPECT_EQ(row(t, "illumination.high").thesis, 50);
  EXPECT_EQ(row(t, "illumination.high").here, 16);
  ASSERT_EQ(row(t, "illumination.high").fps.size(), 5u);
  EXPECT_NEAR(row(t, "illumination.high").fps[3].second, 50.0, 1e-9);
  EXPECT_EQ(row(t, "shading.high").here, 0);        // measured, never within budget
  EXPECT_EQ(row(t, "reflection.high").here, -1);    // not measured
  EXPECT_EQ(row(t, "physics.cpu.high").here, 125);  // counted by objects
  EXPECT_EQ(row(t, "physics.cpu.high").quantity, "objects");
}

}  // namespace
}  // namespace frameplan::validate
