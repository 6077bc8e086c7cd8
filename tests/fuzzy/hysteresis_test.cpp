// Hysteresis: no flicker near a boundary; a switch after K evaluations or on a clear margin.
#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/hysteresis.h"

namespace frameplan::fuzzy {
namespace {

TEST(Hysteresis, FirstDecisionIsTakenAtOnce) {
  Hysteresis h;
  const double m[] = {0.2, 0.7};
  EXPECT_EQ(h.selection(), -1);
  EXPECT_EQ(h.update(m, 2), 1);
}

TEST(Hysteresis, SuppressesFlickerNearABoundary) {
  Hysteresis h({0.1, 3});
  const double a[] = {0.52, 0.48};  // a wins narrowly
  const double b[] = {0.48, 0.52};  // b wins narrowly
  EXPECT_EQ(h.update(a, 2), 0);
  for (int i = 0; i < 20; ++i) {  // alternating narrow wins: never K in a row, never by the margin
    EXPECT_EQ(h.update(i % 2 ? a : b, 2), 0) << i;
  }
}

TEST(Hysteresis, SwitchesAfterKInARow) {
  Hysteresis h({0.1, 3});
  const double a[] = {0.52, 0.48}, b[] = {0.48, 0.52};
  h.update(a, 2);
  EXPECT_EQ(h.update(b, 2), 0);
  EXPECT_EQ(h.update(b, 2), 0);
  EXPECT_EQ(h.update(b, 2), 1);  // third in a row
  // An interrupted streak starts again.
  EXPECT_EQ(h.update(a, 2), 1);
  EXPECT_EQ(h.update(b, 2), 1);
  EXPECT_EQ(h.update(a, 2), 1);
  EXPECT_EQ(h.update(a, 2), 1);
  EXPECT_EQ(h.update(a, 2), 0);
}

TEST(Hysteresis, SwitchesAtOnceOnTheMargin) {
  Hysteresis h({0.1, 3});
  const double a[] = {0.6, 0.4}, clear_b[] = {0.3, 0.45};
  h.update(a, 2);
  EXPECT_EQ(h.update(clear_b, 2), 1);  // lead 0.15 >= 0.1
}

TEST(Hysteresis, HoldsWhenNothingApplies) {
  Hysteresis h;
  const double a[] = {0.6, 0.4}, none[] = {0.0, 0.0};
  h.update(a, 2);
  EXPECT_EQ(h.update(none, 2), 0);
}

TEST(Hysteresis, SettingsAreValidated) {
  EXPECT_FALSE((HysteresisSettings{-0.1, 3}.validate().empty()));
  EXPECT_FALSE((HysteresisSettings{0.1, 0}.validate().empty()));
  EXPECT_TRUE(HysteresisSettings{}.validate().empty());
  EXPECT_THROW(Hysteresis(HysteresisSettings{2.0, 3}), InputError);
}

TEST(Hysteresis, OverAnEngineNearATermBoundary) {
  const std::string fcl =
      "FUNCTION_BLOCK h VAR_INPUT load : REAL; END_VAR VAR_OUTPUT quality : REAL; END_VAR\n"
      "FUZZIFY load RANGE := (0 .. 1); TERM light := Ramp 1 0; TERM heavy := Ramp 0 1; END_FUZZIFY\n"
      "DEFUZZIFY quality RANGE := (0 .. 1); TERM low := Triangle 0 0 1; TERM high := Triangle 0 1 1;\n"
      "METHOD : COG; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF load IS heavy THEN quality IS low; RULE 2 : IF load IS light THEN quality IS high;\n"
      "END_RULEBLOCK END_FUNCTION_BLOCK";
  Engine engine = Engine::compile(read_fcl(fcl));
  SelectionHysteresis held(engine);
  int raw_switches = 0, held_switches = 0;
  std::string last_raw, last_held;
  for (int frame = 0; frame < 100; ++frame) {
    const double load = 0.5 + (frame % 2 ? 0.01 : -0.01);  // jitter around the boundary
    double quality = 0;
    engine.evaluate(&load, &quality);
    held.update(&quality);
    const std::string raw(engine.term_name(0, static_cast<std::size_t>(engine.choose_term(0, quality).best)));
    const std::string kept(held.selected_term(0));
    if (frame > 0 && raw != last_raw) ++raw_switches;
    if (frame > 0 && kept != last_held) ++held_switches;
    last_raw = raw;
    last_held = kept;
  }
  EXPECT_GT(raw_switches, 90);  // without hysteresis it flickers every frame
  EXPECT_EQ(held_switches, 0);
}

}  // namespace
}  // namespace frameplan::fuzzy
