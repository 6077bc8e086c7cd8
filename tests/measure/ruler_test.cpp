// The ruler (measure/ruler.h): a real reading in the real renderer, and the drift's
// arithmetic and wording on readings with known values.
#include "frameplan/measure/ruler.h"

#include <gtest/gtest.h>

namespace frameplan::measure {
namespace {

RulerReading reading(double median, double low, double high) {
  RulerReading r;
  r.measured = true;
  r.median_ms = median;
  r.ci_low_ms = low;
  r.ci_high_ms = high;
  r.frames = 20;
  return r;
}

TEST(Ruler, ReadsTheRulerFrameInTheRenderer) {
  const RulerReading r = read_ruler({});
  ASSERT_TRUE(r.measured) << r.error;
  EXPECT_GT(r.median_ms, 0);
  EXPECT_LE(r.ci_low_ms, r.median_ms);
  EXPECT_GE(r.ci_high_ms, r.median_ms);
  EXPECT_GE(r.frames, 20);
}

TEST(Ruler, DriftIsTheRatioOfTheReadingsAndSignificantOnlyWhenTheirIntervalsPart) {
  Drift d{reading(10, 9.8, 10.2), reading(11, 10.7, 11.3)};
  EXPECT_NEAR(d.relative(), 0.10, 1e-12);
  EXPECT_TRUE(d.significant());
  EXPECT_NE(d.line().find("+10.0%"), std::string::npos) << d.line();
  EXPECT_NE(d.line().find("beyond the ruler's noise"), std::string::npos) << d.line();

  Drift overlap{reading(10, 9.5, 10.5), reading(10.3, 10.1, 10.6)};
  EXPECT_NEAR(overlap.relative(), 0.03, 1e-12);
  EXPECT_FALSE(overlap.significant());
  EXPECT_NE(overlap.line().find("within the ruler's noise"), std::string::npos) << overlap.line();

  Drift faster{reading(10, 9.9, 10.1), reading(8, 7.9, 8.1)};
  EXPECT_NEAR(faster.relative(), -0.2, 1e-12);
  EXPECT_TRUE(faster.significant());
}

TEST(Ruler, AReadingThatFailedMakesTheDriftUnknownAndSaysWhy) {
  RulerReading failed;
  failed.error = "no GL context";
  const Drift d{reading(10, 9.8, 10.2), failed};
  EXPECT_EQ(d.relative(), 0.0);
  EXPECT_FALSE(d.significant());
  EXPECT_NE(d.line().find("unknown"), std::string::npos);
  EXPECT_NE(d.line().find("no GL context"), std::string::npos);
}

}  // namespace
}  // namespace frameplan::measure
