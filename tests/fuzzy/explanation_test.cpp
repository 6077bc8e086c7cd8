// Explanations: memberships, rule strengths, shape, crisp value, chosen term and runner-up.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

constexpr const char* kKb = R"(
FUNCTION_BLOCK shadows_like
VAR_INPUT lights : REAL; distance : REAL; END_VAR
VAR_OUTPUT shadows : REAL; END_VAR
FUZZIFY lights RANGE := (0 .. 20); TERM few := Ramp 8 2; TERM many := Ramp 2 14; END_FUZZIFY
FUZZIFY distance RANGE := (0 .. 90); TERM near := Ramp 60 30; TERM far := Ramp 30 60; END_FUZZIFY
DEFUZZIFY shadows RANGE := (0 .. 2);
  TERM shadow_map := Triangle 0 0 1; TERM chan_durand := Triangle 0 1 2; TERM octree_sse := Triangle 1 2 2;
  METHOD : COG; DEFAULT := nan;
END_DEFUZZIFY
RULEBLOCK r
  RULE 1 : IF lights IS many AND distance IS near THEN shadows IS chan_durand;
  RULE 2 : IF lights IS few AND distance IS far THEN shadows IS shadow_map WITH 0.8;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";

TEST(Explanation, RecordsEveryStep) {
  Engine e = Engine::compile(read_fcl(kKb));
  const double in[2] = {8.0, 40.0};
  double out = 0;
  e.evaluate(in, &out);
  const Explanation ex = e.explain(in);
  ASSERT_EQ(ex.inputs.size(), 2u);
  EXPECT_EQ(ex.inputs[0].memberships[1].term, "many");
  EXPECT_NEAR(ex.inputs[0].memberships[1].degree, 0.5, 1e-12);
  EXPECT_NEAR(ex.inputs[1].memberships[0].degree, 20.0 / 30.0, 1e-12);
  ASSERT_EQ(ex.rules.size(), 2u);
  EXPECT_NEAR(ex.rules[0].strength, 0.5, 1e-12);
  EXPECT_NEAR(ex.rules[1].antecedent, 0.0, 1e-12);
  EXPECT_EQ(ex.rules[1].weight, 0.8);
  EXPECT_EQ(ex.rules[1].text, "if lights is few and distance is far then shadows is shadow_map with 0.8");
  ASSERT_EQ(ex.outputs.size(), 1u);
  const OutputExplanation& o = ex.outputs[0];
  EXPECT_EQ(o.value, out);
  EXPECT_NEAR(o.value, 1.0, 1e-12);
  EXPECT_TRUE(o.exact);
  EXPECT_EQ(o.chosen, "chan_durand");
  EXPECT_NEAR(o.chosen_membership, 1.0, 1e-12);
  EXPECT_NEAR(o.margin, o.chosen_membership - o.runner_up_membership, 1e-15);
  EXPECT_FALSE(o.shape.empty());
  // The shape is the clipped triangle: its vertices (0, 0), (0.5, 0.5), (1.5, 0.5), (2, 0).
  double peak = 0;
  for (const auto& [x, y] : o.shape) peak = std::max(peak, y);
  EXPECT_NEAR(peak, 0.5, 1e-12);
  EXPECT_NE(ex.to_text().find("chosen: chan_durand"), std::string::npos) << ex.to_text();
}

TEST(Explanation, JsonCarriesTheSame) {
  Engine e = Engine::compile(read_fcl(kKb));
  const double in[2] = {4.0, 70.0};
  const auto j = nlohmann::json::parse(e.explain(in).to_json());
  EXPECT_EQ(j["outputs"][0]["chosen"], "shadow_map");
  EXPECT_EQ(j["rules"].size(), 2u);
  EXPECT_NEAR(j["inputs"][0]["memberships"]["few"].get<double>(), 4.0 / 6.0, 1e-12);
  EXPECT_TRUE(j["outputs"][0]["shape"].is_array());
  // No rule fired: value null (nan), and said so.
  const double none[2] = {8.0, 90.0};  // many = 0.5 but distance not near; few = 0
  const auto k = nlohmann::json::parse(e.explain(none).to_json());
  EXPECT_TRUE(k["outputs"][0]["no_rule_fired"].get<bool>());
  EXPECT_TRUE(k["outputs"][0]["value"].is_null());
  EXPECT_TRUE(k["outputs"][0]["chosen"].is_null());
}

}  // namespace
}  // namespace frameplan::fuzzy
