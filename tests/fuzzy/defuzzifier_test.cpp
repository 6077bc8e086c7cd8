// Defuzzifiers against hand-computed values, and the exact ones against fine numerical
// integration on randomised piecewise-linear rule bases (fixed seeds).
#include <cmath>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

// One input x in [0, 1] with term `hi` = x, one output y with the given terms and method.
std::string one_rule_kb(const std::string& y_terms, const std::string& method, const std::string& act,
                        const std::string& range = "0 .. 10", const std::string& rules = "RULE 1 : IF x IS hi THEN y IS a;") {
  return "FUNCTION_BLOCK t\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
         "FUZZIFY x RANGE := (0 .. 1); TERM hi := Ramp 0 1; END_FUZZIFY\n"
         "DEFUZZIFY y RANGE := (" + range + "); " + y_terms + " METHOD : " + method +
         "; ACCU : MAX; DEFAULT := nan; END_DEFUZZIFY\n"
         "RULEBLOCK r AND : MIN; ACT : " + act + "; " + rules + " END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
}

double eval1(const std::string& fcl, double x, const EngineSettings& settings = {}) {
  Engine e = Engine::compile(read_fcl(fcl), settings);
  double y = 0.0;
  EXPECT_EQ(e.evaluate(&x, &y), EvalStatus::kOk);
  return y;
}

constexpr double kExactTol = 1e-12;  // closed-form integration: rounding only

TEST(Defuzzifiers, SymmetricClippedTriangle) {
  const std::string a = "TERM a := Triangle 0 5 10;";
  EXPECT_NEAR(eval1(one_rule_kb(a, "COG", "MIN"), 0.5), 5.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "COA", "MIN"), 0.5), 5.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "MM", "MIN"), 0.5), 5.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "LM", "MIN"), 0.5), 2.5, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "RM", "MIN"), 0.5), 7.5, kExactTol);
}

TEST(Defuzzifiers, RightTriangleByHand) {
  // Triangle 0 0 10: a vertical edge at 0, falling to 0 at 10.
  const std::string a = "TERM a := Triangle 0 0 10;";
  EXPECT_NEAR(eval1(one_rule_kb(a, "COG", "MIN"), 1.0), 10.0 / 3.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "COA", "MIN"), 1.0), 10.0 - std::sqrt(50.0), 1e-12);
  EXPECT_NEAR(eval1(one_rule_kb(a, "COG", "PROD"), 0.5), 10.0 / 3.0, kExactTol);  // scaling keeps the centroid
  // Clipped at 0.5: 0.5 on [0, 5], then 1 - x/10. Area 3.75, moment 14.58333...
  EXPECT_NEAR(eval1(one_rule_kb(a, "COG", "MIN"), 0.5), (6.25 + 25.0 / 3.0) / 3.75, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "LM", "MIN"), 0.5), 0.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "RM", "MIN"), 0.5), 5.0, kExactTol);
  EXPECT_NEAR(eval1(one_rule_kb(a, "MM", "MIN"), 0.5), 2.5, kExactTol);
  // COA of the clipped shape: 0.5 t = 3.75 / 2 -> t = 3.75.
  EXPECT_NEAR(eval1(one_rule_kb(a, "COA", "MIN"), 0.5), 3.75, kExactTol);
}

TEST(Defuzzifiers, TwoOverlappingTermsCrossAtTheRightPlace) {
  // a = Triangle 0 4 8 at 1, b = Triangle 4 8 12 at 0.5 (MAX): the envelope follows a
  // down to where it meets b's plateau (x = 6), b's plateau to 10, then b down to 12.
  const std::string terms = "TERM a := Triangle 0 4 8; TERM b := Triangle 4 8 12;";
  const std::string rules = "RULE 1 : IF x IS hi THEN y IS a; RULE 2 : IF x IS hi THEN y IS b WITH 0.5;";
  const std::string kb = one_rule_kb(terms, "COG", "MIN", "0 .. 12", rules);
  // Pieces: [0,4] rise 0->1, [4,6] fall 1->0.5, [6,10] flat 0.5, [10,12] fall 0.5->0.
  const double area = 2.0 + 1.5 + 2.0 + 0.5;
  const double moment = (4.0 / 6.0) * (1.0 * (0.0 + 8.0)) + (2.0 / 6.0) * (1.0 * (8.0 + 6.0) + 0.5 * (4.0 + 12.0)) +
                        0.5 * (100.0 - 36.0) / 2.0 + (2.0 / 6.0) * (0.5 * (20.0 + 12.0));
  EXPECT_NEAR(eval1(kb, 1.0), moment / area, kExactTol);
}

TEST(Defuzzifiers, SingletonsWeightedAverageAndSum) {
  const std::string fcl =
      "FUNCTION_BLOCK s\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; z : REAL; END_VAR\n"
      "FUZZIFY x RANGE := (0 .. 1); TERM a := Triangle 0 0.5 1; TERM b := Triangle 0 0.25 1; END_FUZZIFY\n"
      "DEFUZZIFY y RANGE := (0 .. 1); TERM p := 0.2; TERM q := 0.8; METHOD : COGS; ACCU : MAX; END_DEFUZZIFY\n"
      "DEFUZZIFY z RANGE := (0 .. 1); TERM p := 0.2; TERM q := 0.8; METHOD : COGSS; ACCU : MAX; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF x IS a THEN y IS p, z IS p; RULE 2 : IF x IS b THEN y IS p, z IS p;\n"
      "RULE 3 : IF x IS b THEN y IS q, z IS q WITH 0.5; END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  Engine e = Engine::compile(read_fcl(fcl));
  const double x = 0.4;  // a = 0.8, b = 0.8; p accumulates max(0.8, 0.8), q = 0.4
  double out[2];
  ASSERT_EQ(e.evaluate(&x, out), EvalStatus::kOk);
  EXPECT_NEAR(out[0], (0.8 * 0.2 + 0.4 * 0.8) / 1.2, kExactTol);
  EXPECT_NEAR(out[1], 0.8 * 0.2 + 0.4 * 0.8, kExactTol);
}

TEST(Defuzzifiers, AdaptiveGaussianCentroidToTolerance) {
  // A Gaussian (mean 2, sd 1) truncated to [0, 10]: centroid mu + sd (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
  const std::string kb = one_rule_kb("TERM a := Gaussian 2 1;", "COG", "MIN");
  const auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  const auto Phi = [](double z) { return 0.5 * (1.0 + std::erf(z / std::sqrt(2.0))); };
  const double expected = 2.0 + (phi(-2.0) - phi(8.0)) / (Phi(8.0) - Phi(-2.0));
  EXPECT_NEAR(eval1(kb, 1.0), expected, 1e-9 * 10.0);  // the stated tolerance: 1e-9 of the range
  // Bisector: the median of the truncated normal.
  const double median_p = Phi(-2.0) + 0.5 * (Phi(8.0) - Phi(-2.0));
  double lo = 0, hi = 10;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (Phi(m - 2.0) < median_p ? lo : hi) = m;
  }
  EXPECT_NEAR(eval1(one_rule_kb("TERM a := Gaussian 2 1;", "COA", "MIN"), 1.0), lo, 1e-9 * 10.0);
  // Maxima of a Gaussian clipped at 0.5: the plateau where exp(-z^2/2) >= 0.5.
  const double half_width = std::sqrt(2.0 * std::log(2.0));
  EXPECT_NEAR(eval1(one_rule_kb("TERM a := Gaussian 2 1;", "LM", "MIN"), 0.5), 2.0 - half_width, 1e-8);
  EXPECT_NEAR(eval1(one_rule_kb("TERM a := Gaussian 2 1;", "RM", "MIN"), 0.5), 2.0 + half_width, 1e-8);
  EXPECT_NEAR(eval1(one_rule_kb("TERM a := Gaussian 2 1;", "MM", "MIN"), 0.5), 2.0, 1e-8);
  // An unclipped peak: located to about 1e-6 of its width (flat top of a smooth peak).
  EXPECT_NEAR(eval1(one_rule_kb("TERM a := Gaussian 2 1;", "MM", "PROD"), 0.5), 2.0, 1e-5);
}

TEST(Defuzzifiers, SampledModeFollowsFuzzyliteConvention) {
  // Centroid at resolution 4 over [0, 10]: samples at 1.25, 3.75, 6.25, 8.75.
  const std::string kb = one_rule_kb("TERM a := Triangle 0 0 10;", "COG", "MIN");
  EngineSettings s;
  s.mode = DefuzzificationMode::kSampled;
  s.resolution = 4;
  const double y[] = {0.875, 0.625, 0.375, 0.125};
  const double x[] = {1.25, 3.75, 6.25, 8.75};
  double num = 0, den = 0;
  for (int i = 0; i < 4; ++i) {
    num += x[i] * y[i];
    den += y[i];
  }
  EXPECT_NEAR(eval1(kb, 1.0, s), num / den, kExactTol);
}

// ---- Exact against fine numerical integration ------------------------------------------

// Fewer cases under the sanitizers, which run about ten times slower.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kKbs = 6;
#else
constexpr int kKbs = 20;
#endif

std::string random_pl_term(std::mt19937& rng, const std::string& name, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  std::uniform_int_distribution<int> kind(0, 4);
  std::vector<double> p(4);
  for (double& v : p) v = u(rng);
  std::sort(p.begin(), p.end());
  std::ostringstream out;
  out.precision(17);
  out << "TERM " << name << " := ";
  switch (kind(rng)) {
    case 0: out << "Triangle " << p[0] << ' ' << p[1] << ' ' << p[3]; break;
    case 1: out << "Trapezoid " << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << p[3]; break;
    case 2: out << "Rectangle " << p[1] << ' ' << p[2]; break;
    case 3: out << "Ramp " << (rng() % 2 ? p[0] : p[3]) << ' ' << (rng() % 2 ? p[1] : p[2]); break;
    default: {
      std::uniform_real_distribution<double> m(0.0, 1.0);
      for (int i = 0; i < 4; ++i) out << '(' << p[i] << ", " << m(rng) << ") ";
    }
  }
  out << ";";
  return out.str();
}

std::string random_kb(std::mt19937& rng, const std::string& method, int rules) {
  static const char* kAct[] = {"MIN", "PROD"};
  static const char* kAccu[] = {"MAX", "UMAX", "BSUM", "NSUM"};
  std::ostringstream fcl;
  fcl << "FUNCTION_BLOCK r\nVAR_INPUT x1 : REAL; x2 : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n";
  for (const char* x : {"x1", "x2"}) {
    fcl << "FUZZIFY " << x << " RANGE := (0 .. 1);\n";
    for (int t = 0; t < 3; ++t) fcl << random_pl_term(rng, "t" + std::to_string(t), -0.2, 1.2) << '\n';
    fcl << "END_FUZZIFY\n";
  }
  fcl << "DEFUZZIFY y RANGE := (-5 .. 5);\n";
  for (int t = 0; t < 4; ++t) fcl << random_pl_term(rng, "o" + std::to_string(t), -6, 6) << '\n';
  fcl << "METHOD : " << method << "; ACCU : " << kAccu[rng() % 4] << "; DEFAULT := nan; END_DEFUZZIFY\n";
  fcl << "RULEBLOCK b AND : " << (rng() % 2 ? "MIN" : "PROD") << "; OR : MAX; ACT : " << kAct[rng() % 2] << ";\n";
  std::uniform_real_distribution<double> w(0.1, 1.0);
  for (int r = 0; r < rules; ++r) {
    fcl << "RULE " << r + 1 << " : IF x1 IS t" << rng() % 3 << (rng() % 2 ? " AND " : " OR ") << "x2 IS t"
        << rng() % 3 << " THEN y IS o" << rng() % 4 << " WITH " << w(rng) << ";\n";
  }
  fcl << "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return fcl.str();
}

// The reference: the aggregated shape rebuilt here from the public pieces (the rule
// strengths the explanation reports, membership(), compute()) and integrated by the
// trapezoid rule on kSamples points, or scanned on them for the maxima.
double reference(const KnowledgeBase& kb, const Explanation& ex, const std::string& method) {
  const OutputVariable& y = kb.outputs[0];
  const RuleBlock& block = kb.rule_blocks[0];
  const SNorm accu = *y.accumulation;
  constexpr int kSamples = 200001;
  std::vector<double> xs(kSamples), mu(kSamples);
  std::vector<std::pair<const Term*, double>> fired;
  for (std::size_t r = 0; r < block.rules.size(); ++r) {
    if (!(ex.rules[r].strength > 0.0)) continue;
    for (const Term& t : y.terms) {
      if (t.name == block.rules[r].conclusions[0].term) fired.emplace_back(&t, ex.rules[r].strength);
    }
  }
  for (int i = 0; i < kSamples; ++i) {
    const double x = y.minimum + (y.maximum - y.minimum) * i / (kSamples - 1);
    double acc = 0.0;
    for (const auto& [t, s] : fired) acc = compute(accu, acc, compute(block.implication, membership(*t, x), s));
    xs[i] = x;
    mu[i] = acc;
  }
  const double dx = xs[1] - xs[0];
  double area = 0, moment = 0, ymax = 0;
  for (int i = 0; i + 1 < kSamples; ++i) {
    area += 0.5 * (mu[i] + mu[i + 1]) * dx;
    moment += 0.5 * (mu[i] * xs[i] + mu[i + 1] * xs[i + 1]) * dx;
  }
  for (double m : mu) ymax = std::max(ymax, m);
  if (!(ymax > 0.0)) return std::nan("");
  if (method == "COG") return moment / area;
  if (method == "COA") {
    double cum = 0;
    for (int i = 0; i + 1 < kSamples; ++i) {
      cum += 0.5 * (mu[i] + mu[i + 1]) * dx;
      if (cum >= 0.5 * area) return xs[i + 1];
    }
    return xs.back();
  }
  const double thr = ymax * (1.0 - 1e-9);
  int first = 0;
  while (mu[first] < thr) ++first;
  if (method == "LM") return xs[first];
  int last = kSamples - 1;
  while (mu[last] < thr) --last;
  if (method == "RM") return xs[last];
  int end = first;
  while (end + 1 < kSamples && mu[end + 1] >= thr) ++end;
  return 0.5 * (xs[first] + xs[end]);
}

void exact_matches_fine_integration(const std::string& method, double tolerance, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int kb_i = 0; kb_i < kKbs; ++kb_i) {
    const std::string fcl = random_kb(rng, method, 4 + static_cast<int>(rng() % 6));
    const KnowledgeBase kb = read_fcl(fcl);
    Engine exact = Engine::compile(kb);
    for (int c = 0; c < 3; ++c) {
      const double in[2] = {u(rng), u(rng)};
      double a = 0;
      exact.evaluate(in, &a);
      const double b = reference(kb, exact.explain(in), method);
      if (std::isnan(a) || std::isnan(b)) {
        EXPECT_EQ(std::isnan(a), std::isnan(b)) << fcl << " at " << in[0] << ", " << in[1];
        continue;
      }
      ++compared;
      EXPECT_NEAR(a, b, tolerance * 10.0) << method << "\n" << fcl << " at " << in[0] << ", " << in[1];
    }
  }
  EXPECT_GT(compared, kKbs);
}

// The reference is off by O(dx) = 5e-6 of the range at jumps and plateau edges; the
// tolerance is 1e-5 of the range.
TEST(ExactDefuzzification, CentroidMatchesFineIntegration) { exact_matches_fine_integration("COG", 1e-5, 1); }
TEST(ExactDefuzzification, BisectorMatchesFineIntegration) { exact_matches_fine_integration("COA", 1e-5, 2); }
TEST(ExactDefuzzification, MaximaMatchFineSampling) {
  exact_matches_fine_integration("LM", 1e-5, 3);
  exact_matches_fine_integration("RM", 1e-5, 4);
  exact_matches_fine_integration("MM", 1e-5, 5);
}

}  // namespace
}  // namespace frameplan::fuzzy
