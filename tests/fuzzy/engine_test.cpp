// The compiled engine: by-name calls, batches, defaults, clamping, chaining (thesis F2)
// and the hard cases that must stay numerically stable.
#include <cmath>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// x in [lo, hi] with a rising ramp; y in [lo, hi] with the given output terms.
std::string scaled_kb(double lo, double hi, const std::string& y_terms, const std::string& rules,
                      const std::string& method = "COG", const std::string& act = "MIN",
                      const std::string& default_value = "nan") {
  std::ostringstream out;
  out.precision(17);
  out << "FUNCTION_BLOCK t\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
      << "FUZZIFY x RANGE := (" << lo << " .. " << hi << "); TERM hi := Ramp " << lo << ' ' << hi
      << "; TERM lo := Ramp " << hi << ' ' << lo << "; END_FUZZIFY\n"
      << "DEFUZZIFY y RANGE := (" << lo << " .. " << hi << "); " << y_terms << " METHOD : " << method
      << "; ACCU : MAX; DEFAULT := " << default_value << "; END_DEFUZZIFY\n"
      << "RULEBLOCK r AND : MIN; ACT : " << act << "; " << rules << " END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return out.str();
}

double eval1(const std::string& fcl, double x) {
  Engine e = Engine::compile(read_fcl(fcl));
  double y = 0;
  EXPECT_EQ(e.evaluate(&x, &y), EvalStatus::kOk);
  return y;
}

TEST(Engine, ByNameCallsAndChosenTerm) {
  const std::string fcl = scaled_kb(0, 10, "TERM low_q := Triangle 0 0 5; TERM high_q := Triangle 5 10 10;",
                                    "RULE 1 : IF x IS hi THEN y IS high_q; RULE 2 : IF x IS lo THEN y IS low_q;");
  Engine e = Engine::compile(read_fcl(fcl));
  e.set_input("x", 9.0);
  e.process();
  EXPECT_EQ(e.chosen_term("y"), "high_q");
  e.set_input("x", 1.0);
  e.process();
  EXPECT_EQ(e.chosen_term("y"), "low_q");
  EXPECT_THROW(e.set_input("nope", 1.0), InputError);
  EXPECT_THROW(e.output("nope"), InputError);
  const TermChoice c = e.choose_term(0, e.output("y"));
  EXPECT_EQ(c.best, 0);
  EXPECT_EQ(c.runner_up, 1);
  EXPECT_NEAR(c.margin, c.best_membership - c.runner_up_membership, 1e-15);
}

TEST(Engine, BatchMatchesSingleCalls) {
  const std::string fcl = scaled_kb(0, 10, "TERM a := Triangle 0 2 6; TERM b := Trapezoid 3 6 8 10;",
                                    "RULE 1 : IF x IS hi THEN y IS b; RULE 2 : IF x IS lo THEN y IS a;");
  Engine e = Engine::compile(read_fcl(fcl));
  std::vector<double> in, out(101);
  for (int i = 0; i <= 100; ++i) in.push_back(i / 10.0);
  in[50] = kNan;
  EXPECT_EQ(e.evaluate_batch(in.data(), in.size(), out.data()), 1u);
  for (int i = 0; i <= 100; ++i) {
    double y = 0;
    e.evaluate(&in[i], &y);
    if (i == 50) {
      EXPECT_TRUE(std::isnan(out[i]));
    } else {
      EXPECT_EQ(out[i], y) << i;  // bit for bit: the same code
    }
  }
}

TEST(Engine, NoRuleFiredGivesDefaultOrNan) {
  const std::string rules = "RULE 1 : IF x IS hi THEN y IS a;";
  EXPECT_TRUE(std::isnan(eval1(scaled_kb(0, 10, "TERM a := Triangle 0 5 10;", rules), 0.0)));
  EXPECT_EQ(eval1(scaled_kb(0, 10, "TERM a := Triangle 0 5 10;", rules, "COG", "MIN", "7.5"), 0.0), 7.5);
  Engine e = Engine::compile(read_fcl(scaled_kb(0, 10, "TERM a := Triangle 0 5 10;", rules)));
  const double x = 0.0;
  const Explanation ex = e.explain(&x);
  ASSERT_EQ(ex.outputs.size(), 1u);
  EXPECT_TRUE(ex.outputs[0].no_rule_fired);
  EXPECT_NE(ex.to_text().find("no rule fired"), std::string::npos);
}

TEST(Engine, DefaultNoChangeKeepsThePreviousValue) {
  const std::string fcl = scaled_kb(0, 10, "TERM a := Triangle 0 0 10;", "RULE 1 : IF x IS hi THEN y IS a;", "COG",
                                    "MIN", "nan | NC");
  Engine e = Engine::compile(read_fcl(fcl));
  double y = 0;
  double x = 10.0;
  e.evaluate(&x, &y);
  EXPECT_NEAR(y, 10.0 / 3.0, 1e-12);
  x = 0.0;
  e.evaluate(&x, &y);
  EXPECT_NEAR(y, 10.0 / 3.0, 1e-12);
  e.reset();
  e.evaluate(&x, &y);
  EXPECT_TRUE(std::isnan(y));
}

TEST(Engine, OutOfRangeIsClampedAndFlaggedNanIsAnError) {
  const std::string fcl = scaled_kb(0, 10, "TERM a := Triangle 0 0 10; TERM b := Triangle 0 10 10;",
                                    "RULE 1 : IF x IS hi THEN y IS b; RULE 2 : IF x IS lo THEN y IS a;");
  Engine e = Engine::compile(read_fcl(fcl));
  double y_max = 0, y_big = 0, y_inf = 0, y_ninf = 0, y_min = 0;
  const double at_max = 10, big = 25, inf = INFINITY, ninf = -INFINITY, at_min = 0;
  e.evaluate(&at_max, &y_max);
  e.evaluate(&big, &y_big);
  e.evaluate(&inf, &y_inf);
  e.evaluate(&ninf, &y_ninf);
  e.evaluate(&at_min, &y_min);
  EXPECT_EQ(y_big, y_max);
  EXPECT_EQ(y_inf, y_max);
  EXPECT_EQ(y_ninf, y_min);
  const Explanation ex = e.explain(&big);
  EXPECT_TRUE(ex.inputs[0].clamped);
  EXPECT_EQ(ex.inputs[0].used_value, 10.0);
  EXPECT_NE(ex.to_text().find("clamped"), std::string::npos);
  double y = 0;
  EXPECT_EQ(e.evaluate(&kNan, &y), EvalStatus::kNanInput);
  EXPECT_TRUE(std::isnan(y));
  EXPECT_THROW(e.explain(&kNan), InputError);
  EXPECT_THROW(e.process(), InputError);  // x was never set
}

// ---- Hard cases -----------------------------------------------------------------------

TEST(HardCases, ZeroWidthTrianglesAndShouldersAndSingletons) {
  // A zero-width triangle has no area: it is defuzzified as the singleton it is.
  EXPECT_NEAR(eval1(scaled_kb(0, 10, "TERM a := Triangle 4 4 4;", "RULE 1 : IF x IS hi THEN y IS a;"), 7.0), 4.0, 1e-12);
  EXPECT_NEAR(eval1(scaled_kb(0, 10, "TERM a := Triangle 4 4 4; TERM b := Triangle 8 8 8;",
                              "RULE 1 : IF x IS hi THEN y IS a; RULE 2 : IF x IS lo THEN y IS b;"),
                    7.5),
              (0.75 * 4 + 0.25 * 8) / 1.0, 1e-12);
  // Shoulders: -inf / inf vertices and zero-width sides.
  EXPECT_NEAR(eval1(scaled_kb(0, 10, "TERM a := Trapezoid -inf -inf 2 4;", "RULE 1 : IF x IS hi THEN y IS a;"), 10.0),
              (2.0 * 1.0 + (2.0 + 2.0 / 3.0) * 1.0) / 3.0, 1e-12);
  EXPECT_NEAR(eval1(scaled_kb(0, 10, "TERM a := Triangle 6 10 inf;", "RULE 1 : IF x IS hi THEN y IS a;"), 10.0),
              6.0 + 2.0 / 3.0 * 4.0, 1e-12);
  // Singleton output terms.
  EXPECT_NEAR(eval1(scaled_kb(0, 10, "TERM a := 3; TERM b := 9;",
                              "RULE 1 : IF x IS hi THEN y IS a; RULE 2 : IF x IS lo THEN y IS b;", "COGS"),
                    2.5),
              (0.25 * 3 + 0.75 * 9), 1e-12);
}

TEST(HardCases, EveryRuleAtZeroAndOneRuleAtTinyStrength) {
  const std::string terms = "TERM a := Triangle 2 5 8;";
  EXPECT_TRUE(std::isnan(eval1(scaled_kb(0, 10, terms, "RULE 1 : IF x IS hi THEN y IS a WITH 0;"), 5.0)));
  // 1e-300: PROD keeps the shape (centroid 5); MIN clips it to a sliver of the support.
  EXPECT_NEAR(eval1(scaled_kb(0, 10, terms, "RULE 1 : IF x IS hi THEN y IS a WITH 1e-300;", "COG", "PROD"), 10.0),
              5.0, 1e-12);
  EXPECT_NEAR(eval1(scaled_kb(0, 10, terms, "RULE 1 : IF x IS hi THEN y IS a WITH 1e-300;", "COG", "MIN"), 10.0),
              5.0, 1e-12);
  EXPECT_NEAR(eval1(scaled_kb(0, 10, terms, "RULE 1 : IF x IS hi THEN y IS a WITH 1e-300;", "COA", "MIN"), 10.0),
              5.0, 1e-9);
}

TEST(HardCases, TinyAndHugeRanges) {
  for (const double scale : {1e-9, 1e12}) {
    std::ostringstream terms;
    terms.precision(17);
    terms << "TERM a := Triangle 0 0 " << 10 * scale << ";";
    const double y = eval1(scaled_kb(0, 10 * scale, terms.str(), "RULE 1 : IF x IS hi THEN y IS a;"), 10 * scale);
    EXPECT_NEAR(y / scale, 10.0 / 3.0, 1e-12) << scale;
    std::ostringstream shifted;
    shifted.precision(17);
    const double y2 = eval1(scaled_kb(0, 10 * scale, terms.str(), "RULE 1 : IF x IS hi THEN y IS a;", "COA"),
                            10 * scale);
    EXPECT_NEAR(y2 / scale, 10.0 - std::sqrt(50.0), 1e-9) << scale;
  }
}

TEST(HardCases, InputsExactlyOnBreakpoints) {
  const std::string fcl = scaled_kb(0, 10, "TERM a := Triangle 0 2 4; TERM b := Triangle 2 4 6; TERM c := Rectangle 4 10;",
                                    "RULE 1 : IF x IS hi THEN y IS c; RULE 2 : IF x IS lo THEN y IS a; "
                                    "RULE 3 : IF x IS lo AND x IS hi THEN y IS b;");
  Engine e = Engine::compile(read_fcl(fcl));
  for (double x : {0.0, 2.0, 4.0, 5.0, 6.0, 10.0}) {
    double y = kNan;
    ASSERT_EQ(e.evaluate(&x, &y), EvalStatus::kOk);
    EXPECT_TRUE(std::isfinite(y)) << x;
    EXPECT_GE(y, 0.0);
    EXPECT_LE(y, 10.0);
  }
}

TEST(HardCases, TermCoveringNoneOfItsRange) {
  // The only output term lies outside [0, 10]: the shape is empty, so the default applies.
  EXPECT_EQ(eval1(scaled_kb(0, 10, "TERM a := Triangle 20 25 30;", "RULE 1 : IF x IS hi THEN y IS a;", "COG", "MIN", "1.5"),
                  10.0),
            1.5);
  // An input term outside the input range never fires.
  const std::string fcl =
      "FUNCTION_BLOCK t VAR_INPUT x : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR\n"
      "FUZZIFY x RANGE := (0 .. 1); TERM far := Triangle 5 6 7; END_FUZZIFY\n"
      "DEFUZZIFY y RANGE := (0 .. 1); TERM a := Triangle 0 0.5 1; METHOD : COG; DEFAULT := 0.25; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF x IS far THEN y IS a; END_RULEBLOCK END_FUNCTION_BLOCK";
  EXPECT_EQ(eval1(fcl, 100.0), 0.25);
}

TEST(HardCases, ThousandRules) {
  std::ostringstream fcl;
  fcl.precision(17);
  fcl << "FUNCTION_BLOCK big VAR_INPUT x : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR\nFUZZIFY x RANGE := (0 .. 1);\n";
  for (int t = 0; t < 10; ++t) fcl << "TERM t" << t << " := Triangle " << t / 10.0 - 0.1 << ' ' << t / 10.0 << ' ' << t / 10.0 + 0.2 << ";\n";
  fcl << "END_FUZZIFY\nDEFUZZIFY y RANGE := (0 .. 100);\n";
  for (int t = 0; t < 20; ++t) fcl << "TERM o" << t << " := Trapezoid " << 5 * t - 4 << ' ' << 5 * t << ' ' << 5 * t + 3 << ' ' << 5 * t + 8 << ";\n";
  fcl << "METHOD : COG; ACCU : MAX; END_DEFUZZIFY\nRULEBLOCK r AND : MIN; ACT : MIN;\n";
  for (int r = 0; r < 1000; ++r) {
    fcl << "RULE " << r + 1 << " : IF x IS t" << r % 10 << " OR x IS t" << (r * 7) % 10 << " THEN y IS o" << (r * 13) % 20
        << " WITH " << 0.001 * (r % 997 + 1) << ";\n";
  }
  fcl << "END_RULEBLOCK END_FUNCTION_BLOCK\n";
  const KnowledgeBase kb = read_fcl(fcl.str());
  Engine exact = Engine::compile(kb);
  EngineSettings fine;
  fine.mode = DefuzzificationMode::kSampled;
  fine.resolution = 100000;
  Engine sampled = Engine::compile(kb, fine);
  for (double x : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    double a = 0, b = 0;
    exact.evaluate(&x, &a);
    sampled.evaluate(&x, &b);
    EXPECT_NEAR(a, b, 1e-4 * 100) << x;  // sampled at 1e5: O(1e-5) of the range
  }
}

// ---- Chaining (thesis F2) -----------------------------------------------------------------

constexpr const char* kChained = R"(
FUNCTION_BLOCK chained
VAR_INPUT lights : REAL; complexity : REAL; END_VAR
VAR_OUTPUT shading : REAL; overly_complex : REAL; END_VAR
FUZZIFY lights RANGE := (0 .. 20); TERM a_lot := Ramp 5 15; END_FUZZIFY
FUZZIFY complexity RANGE := (0 .. 1); TERM high := Ramp 0.3 0.9; END_FUZZIFY
DEFUZZIFY shading RANGE := (0 .. 3);
  TERM low := Triangle 0 0 1.5; TERM high := Triangle 1.5 3 3; METHOD : COG; DEFAULT := 3;
END_DEFUZZIFY
DEFUZZIFY overly_complex RANGE := (0 .. 1);
  TERM no := Triangle 0 0 1; TERM yes := Triangle 0 1 1; METHOD : COG; DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK use  // listed first on purpose: outputs are ordered by dependency, not by text
  RULE 1 : IF overly_complex IS yes THEN shading IS low;
  RULE 2 : IF overly_complex IS no THEN shading IS high;
END_RULEBLOCK
RULEBLOCK derive
  RULE 1 : IF lights IS a_lot AND complexity IS high THEN overly_complex IS yes;
  RULE 2 : IF NOT (lights IS a_lot AND complexity IS high) THEN overly_complex IS no;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";

// Crisp chaining (frameplan's extension): an antecedent on an output reads the membership
// at the output's defuzzified value, outputs computed in dependency order.
TEST(Chaining, CrispChainingComputesOutputsInDependencyOrder) {
  const std::string crisp = std::string("// frameplan: chaining crisp\n") + kChained;
  const KnowledgeBase kb = read_fcl(crisp);
  EXPECT_EQ(kb.chaining, Chaining::kCrisp);
  Engine e = Engine::compile(kb);
  const double in[2] = {14.0, 0.8};
  double out[2];
  ASSERT_EQ(e.evaluate(in, out), EvalStatus::kOk);
  // Step by step: derive overly_complex, then feed its crisp value to the second block.
  const double strength = std::min((14.0 - 5.0) / 10.0, (0.8 - 0.3) / 0.6);  // 0.8333 / 0.9 -> 0.8333
  const std::string first =
      "FUNCTION_BLOCK f VAR_INPUT s : REAL; END_VAR VAR_OUTPUT oc : REAL; END_VAR\n"
      "FUZZIFY s RANGE := (0 .. 1); TERM v := Ramp 0 1; TERM nv := Ramp 1 0; END_FUZZIFY\n"
      "DEFUZZIFY oc RANGE := (0 .. 1); TERM no := Triangle 0 0 1; TERM yes := Triangle 0 1 1; METHOD : COG; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF s IS v THEN oc IS yes; RULE 2 : IF s IS nv THEN oc IS no; END_RULEBLOCK END_FUNCTION_BLOCK";
  Engine f = Engine::compile(read_fcl(first));
  double oc = 0;
  f.evaluate(&strength, &oc);
  EXPECT_NEAR(out[1], oc, 1e-12);
  const std::string second =
      "FUNCTION_BLOCK g VAR_INPUT oc : REAL; END_VAR VAR_OUTPUT sh : REAL; END_VAR\n"
      "FUZZIFY oc RANGE := (0 .. 1); TERM no := Triangle 0 0 1; TERM yes := Triangle 0 1 1; END_FUZZIFY\n"
      "DEFUZZIFY sh RANGE := (0 .. 3); TERM low := Triangle 0 0 1.5; TERM high := Triangle 1.5 3 3; METHOD : COG; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF oc IS yes THEN sh IS low; RULE 2 : IF oc IS no THEN sh IS high; END_RULEBLOCK END_FUNCTION_BLOCK";
  Engine g = Engine::compile(read_fcl(second));
  double sh = 0;
  g.evaluate(&oc, &sh);
  EXPECT_NEAR(out[0], sh, 1e-12);
  EXPECT_LT(out[0], 1.5);  // overly complex -> low shading
}

// fuzzylite's chaining (the default): an antecedent on an output reads that term's
// activation degree in the output's aggregated set so far, rules in order, block by block.
TEST(Chaining, ActivationChainingReadsTheDegreeSoFarInRuleOrder) {
  // As written, the block using overly_complex comes first: it reads degree 0 there, no
  // rule on shading fires, and shading takes its DEFAULT.
  Engine as_written = Engine::compile(read_fcl(kChained));
  const double in[2] = {14.0, 0.8};
  double out[2];
  ASSERT_EQ(as_written.evaluate(in, out), EvalStatus::kOk);
  EXPECT_EQ(out[0], 3.0);
  // The crisp reading can be asked of the engine too.
  EngineSettings crisp;
  crisp.chaining = Chaining::kCrisp;
  double crisp_out[2];
  Engine::compile(read_fcl(kChained), crisp).evaluate(in, crisp_out);
  EXPECT_LT(crisp_out[0], 1.5);
  // Derived first: shading's rules read overly_complex's degrees, yes 0.8333 and no
  // 0.1667, the same as an input whose terms have those memberships.
  std::string derive_first = kChained;
  const std::size_t use = derive_first.find("RULEBLOCK use");
  const std::size_t derive = derive_first.find("RULEBLOCK derive");
  const std::size_t end = derive_first.find("END_FUNCTION_BLOCK");
  derive_first = derive_first.substr(0, use) + derive_first.substr(derive, end - derive) +
                 derive_first.substr(use, derive - use) + derive_first.substr(end);
  Engine ordered = Engine::compile(read_fcl(derive_first));
  ASSERT_EQ(ordered.evaluate(in, out), EvalStatus::kOk);
  const double yes = std::min((14.0 - 5.0) / 10.0, (0.8 - 0.3) / 0.6);
  const std::string direct =
      "FUNCTION_BLOCK g VAR_INPUT d : REAL; END_VAR VAR_OUTPUT sh : REAL; END_VAR\n"
      "FUZZIFY d RANGE := (0 .. 1); TERM yes := Ramp 0 1; TERM no := Ramp 1 0; END_FUZZIFY\n"
      "DEFUZZIFY sh RANGE := (0 .. 3); TERM low := Triangle 0 0 1.5; TERM high := Triangle 1.5 3 3; METHOD : COG; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF d IS yes THEN sh IS low; RULE 2 : IF d IS no THEN sh IS high; END_RULEBLOCK END_FUNCTION_BLOCK";
  double sh = 0;
  Engine::compile(read_fcl(direct)).evaluate(&yes, &sh);
  EXPECT_NEAR(out[0], sh, 1e-12);
  EXPECT_NE(out[0], crisp_out[0]);  // the two readings differ here
  // The explanation records the degrees each rule read when it ran.
  const Explanation ex = ordered.explain(in);
  bool saw = false;
  for (const RuleExplanation& r : ex.rules) {
    if (r.block == "use" && r.number == 1) {
      EXPECT_NEAR(r.antecedent, yes, 1e-12);
      saw = true;
    }
  }
  EXPECT_TRUE(saw);
}

TEST(Chaining, TheDirectiveRoundTripsAndAnUnknownOneIsNamed) {
  const std::string crisp = std::string("// frameplan: chaining crisp\n") + kChained;
  const std::string written = write_fcl(read_fcl(crisp));
  EXPECT_NE(written.find("// frameplan: chaining crisp"), std::string::npos) << written;
  EXPECT_EQ(read_fcl(written).chaining, Chaining::kCrisp);
  EXPECT_EQ(write_fcl(read_fcl(kChained)).find("frameplan:"), std::string::npos);
  try {
    read_fcl(std::string("\n  // frameplan: chaining fuzzy\n") + kChained, "d.fcl");
    FAIL() << "accepted an unknown directive";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("d.fcl:2:3"), std::string::npos) << what;
    EXPECT_NE(what.find("'chaining crisp', 'chaining activation' or 'activation METHOD'"), std::string::npos) << what;
  }
  // Other comments stay comments.
  EXPECT_EQ(read_fcl(std::string("// framepla: x\n// frameplan is a tool\n") + kChained).chaining,
            Chaining::kActivation);
}

// fuzzylite's rule-block activation methods, as a comment directive inside the block.
TEST(Activation, DirectivesAreReadPerBlockAndWrittenBack) {
  std::string fcl = kChained;
  fcl.insert(fcl.find("  RULE 1 : IF overly_complex"), "  // frameplan: activation highest 1\n");
  fcl.insert(fcl.find("  RULE 1 : IF lights"), "  // frameplan: activation threshold >= 0.25\n");
  const KnowledgeBase kb = read_fcl(fcl, "a.fcl");
  ASSERT_EQ(kb.rule_blocks.size(), 2u);
  EXPECT_EQ(kb.rule_blocks[0].activation.kind, Activation::Kind::kHighest);
  EXPECT_EQ(kb.rule_blocks[0].activation.count, 1);
  EXPECT_EQ(kb.rule_blocks[1].activation.kind, Activation::Kind::kThreshold);
  EXPECT_EQ(kb.rule_blocks[1].activation.comparison, Activation::Comparison::kGreaterOrEqual);
  EXPECT_EQ(kb.rule_blocks[1].activation.threshold, 0.25);
  const KnowledgeBase back = read_fcl(write_fcl(kb));
  EXPECT_EQ(back.rule_blocks[0].activation, kb.rule_blocks[0].activation);
  EXPECT_EQ(back.rule_blocks[1].activation, kb.rule_blocks[1].activation);
  EXPECT_EQ(activation_text(kb.rule_blocks[1].activation), "threshold >= 0.25");
  const auto rejected = [](const std::string& text, const std::string& fragment) {
    try {
      read_fcl(text, "bad.fcl");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.fcl:"), std::string::npos) << e.what();
    }
  };
  rejected("// frameplan: activation first 2\n" + std::string(kChained), "outside any RULEBLOCK");
  std::string twice = kChained;
  twice.insert(twice.find("  RULE 1 : IF lights"), "  // frameplan: activation first 1\n  // frameplan: activation last 1\n");
  rejected(twice, "a second activation directive");
  std::string bad = kChained;
  bad.insert(bad.find("  RULE 1 : IF lights"), "  // frameplan: activation highest two\n");
  rejected(bad, "expected an activation method");
  bad = kChained;
  bad.insert(bad.find("  RULE 1 : IF lights"), "  // frameplan: activation threshold => 0.5\n");
  rejected(bad, "expected an activation method");
}

// Highest 1: of the two rules deriving overly_complex only the stronger fires.
TEST(Activation, HighestFiresOnlyTheStrongestRules) {
  std::string fcl = kChained;
  fcl.insert(fcl.find("  RULE 1 : IF lights"), "  // frameplan: activation highest 1\n");
  Engine e = Engine::compile(read_fcl(fcl));
  const double in[2] = {14.0, 0.8};  // RULE 1 of derive at 0.8333, RULE 2 at 0.1667
  const Explanation ex = e.explain(in);
  for (const RuleExplanation& r : ex.rules) {
    if (r.block != "derive") continue;
    if (r.number == 1) {
      EXPECT_NEAR(r.strength, 0.8333333333333334, 1e-12);
    }
    if (r.number == 2) {
      EXPECT_NEAR(r.antecedent, 1.0 - 0.8333333333333334, 1e-12);
      EXPECT_EQ(r.strength, 0.0);  // evaluated, not fired
    }
  }
}

TEST(Chaining, CycleIsAnErrorNamingTheVariables) {
  const std::string fcl =
      "// frameplan: chaining crisp\n"
      "FUNCTION_BLOCK c VAR_INPUT x : REAL; END_VAR VAR_OUTPUT a : REAL; b : REAL; END_VAR\n"
      "FUZZIFY x RANGE := (0 .. 1); TERM t := Ramp 0 1; END_FUZZIFY\n"
      "DEFUZZIFY a RANGE := (0 .. 1); TERM t := Ramp 0 1; END_DEFUZZIFY\n"
      "DEFUZZIFY b RANGE := (0 .. 1); TERM t := Ramp 0 1; END_DEFUZZIFY\n"
      "RULEBLOCK r\n RULE 1 : IF x IS t AND b IS t THEN a IS t;\n RULE 2 : IF a IS t THEN b IS t;\nEND_RULEBLOCK END_FUNCTION_BLOCK";
  try {
    read_fcl(fcl, "cycle.fcl");
    FAIL() << "expected a cycle error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cycle"), std::string::npos) << what;
    EXPECT_NE(what.find("a -> b -> a"), std::string::npos) << what;
    EXPECT_NE(what.find("cycle.fcl:"), std::string::npos) << what;
  }
  // Read as fuzzylite reads it, the same rules are no cycle: each reads what the rules
  // before it added (rule 1 reads b at 0, so neither fires).
  const std::string activation = fcl.substr(fcl.find('\n') + 1);
  Engine e = Engine::compile(read_fcl(activation, "cycle.fcl"));
  const double x = 0.9;
  double out[2];
  ASSERT_EQ(e.evaluate(&x, out), EvalStatus::kOk);
  EXPECT_TRUE(std::isnan(out[0]) && std::isnan(out[1]));
  // Asking the engine for the crisp reading of it is the cycle error again.
  EngineSettings crisp;
  crisp.chaining = Chaining::kCrisp;
  EXPECT_THROW(Engine::compile(read_fcl(activation, "cycle.fcl"), crisp), InputError);
}

}  // namespace
}  // namespace frameplan::fuzzy
