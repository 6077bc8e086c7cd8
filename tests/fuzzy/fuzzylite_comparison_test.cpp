// Side by side with fuzzylite 6: the same FCL evaluated by both on thousands of random
// inputs, fuzzylite at resolution 100000, agreement within 1e-5 of each output's range.
// Our engine integrates exactly (or adaptively to 1e-9); fuzzylite samples, so the
// tolerance is fuzzylite's sampling error, not ours.
//
// One documented difference is bridged here: for singleton outputs (COGS) we accumulate
// the degrees of each singleton with the output's ACCU, as IEC 61131-7 says; fuzzylite's
// WeightedAverage ignores ACCU and sums every activation. The two agree when ACCU is the
// unbounded sum, so for singleton outputs the comparison uses that.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <tuple>

#include <fl/Headers.h>
#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"

namespace frameplan::fuzzy {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kCases = 40;  // sanitizers run far slower; keep the suite fast
#else
constexpr int kCases = 400;
#endif
constexpr int kFuzzyliteResolution = 100000;
constexpr double kTolerance = 1e-5;  // of each output's range

void compare_engines(KnowledgeBase kb, fl::Engine* theirs, const std::string& label, int cases, unsigned seed);

void compare_with_fuzzylite(const std::string& fcl, const std::string& label, int cases, unsigned seed) {
  KnowledgeBase kb = read_fcl(fcl, label);
  const std::string written = write_fcl(kb);
  std::unique_ptr<fl::Engine> theirs(fl::FclImporter().fromString(written));
  compare_engines(kb, theirs.get(), label, cases, seed);
}

// Our engine on `kb` against fuzzylite's `theirs` on random inputs.
void compare_engines(KnowledgeBase kb, fl::Engine* theirs, const std::string& label, int cases, unsigned seed) {
  for (OutputVariable& o : kb.outputs) {
    if (o.terms.front().shape == TermShape::kSingleton) o.accumulation = SNorm::kUnboundedSum;
  }
  Engine ours = Engine::compile(kb);
  // fuzzylite's FCL importer knows no activation method (ours is a comment to it): set
  // each rule block's as the knowledge base says.
  for (std::size_t b = 0; b < kb.rule_blocks.size() && b < theirs->numberOfRuleBlocks(); ++b) {
    const Activation& a = kb.rule_blocks[b].activation;
    fl::RuleBlock* block = theirs->getRuleBlock(b);
    using K = Activation::Kind;
    using C = Activation::Comparison;
    switch (a.kind) {
      case K::kGeneral: break;
      case K::kFirst: block->setActivation(new fl::First(a.count, a.threshold)); break;
      case K::kLast: block->setActivation(new fl::Last(a.count, a.threshold)); break;
      case K::kHighest: block->setActivation(new fl::Highest(a.count)); break;
      case K::kLowest: block->setActivation(new fl::Lowest(a.count)); break;
      case K::kProportional: block->setActivation(new fl::Proportional()); break;
      case K::kThreshold: {
        const fl::Threshold::Comparison c =
            a.comparison == C::kLess             ? fl::Threshold::LessThan
            : a.comparison == C::kLessOrEqual    ? fl::Threshold::LessThanOrEqualTo
            : a.comparison == C::kEqual          ? fl::Threshold::EqualTo
            : a.comparison == C::kNotEqual       ? fl::Threshold::NotEqualTo
            : a.comparison == C::kGreaterOrEqual ? fl::Threshold::GreaterThanOrEqualTo
                                                 : fl::Threshold::GreaterThan;
        block->setActivation(new fl::Threshold(c, a.threshold));
        break;
      }
    }
  }
  for (std::size_t o = 0; o < theirs->numberOfOutputVariables(); ++o) {
    if (auto* d = dynamic_cast<fl::IntegralDefuzzifier*>(theirs->getOutputVariable(o)->getDefuzzifier()))
      d->setResolution(kFuzzyliteResolution);
  }
  ASSERT_EQ(theirs->numberOfInputVariables(), ours.input_count());
  std::mt19937 rng(seed);
  std::vector<double> in(ours.input_count()), out(ours.output_count());
  int mismatches = 0, compared = 0, both_nan = 0;
  for (int c = 0; c < cases; ++c) {
    for (std::size_t i = 0; i < in.size(); ++i) {
      std::uniform_real_distribution<double> u(kb.inputs[i].minimum, kb.inputs[i].maximum);
      in[i] = u(rng);
      theirs->getInputVariable(kb.inputs[i].name)->setValue(in[i]);
    }
    ours.evaluate(in.data(), out.data());
    theirs->process();
    for (std::size_t o = 0; o < out.size(); ++o) {
      const OutputVariable& ov = kb.outputs[o];
      const double expected = theirs->getOutputVariable(ov.name)->getValue();
      const double range = ov.maximum - ov.minimum;
      const bool ok = (std::isnan(expected) && std::isnan(out[o])) || std::abs(expected - out[o]) <= kTolerance * range;
      if (std::isnan(expected) && std::isnan(out[o])) ++both_nan; else ++compared;
      if (!ok && ++mismatches <= 5) {
        std::ostringstream where;
        where.precision(17);
        for (std::size_t i = 0; i < in.size(); ++i) where << kb.inputs[i].name << '=' << in[i] << ' ';
        ADD_FAILURE() << label << ": output " << ov.name << " ours " << out[o] << " fuzzylite " << expected
                      << " (difference " << std::abs(expected - out[o]) / range << " of the range) at " << where.str();
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << label;
  EXPECT_GT(compared, cases / 4) << label << ": too few cases fired any rule (" << both_nan << " both nan)";
}

// ---- Generated knowledge bases ----------------------------------------------------------

struct Style {
  std::vector<std::string> input_shapes;
  std::vector<std::string> output_shapes;  // "singleton" for singleton outputs
  std::string method, and_norm, or_norm, act, accu;
  int inputs;
  int rules;
  bool hedges;
};

std::string shape_text(std::mt19937& rng, const std::string& shape, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  const double w = hi - lo;
  std::vector<double> p(4);
  for (double& v : p) v = u(rng);
  std::sort(p.begin(), p.end());
  std::ostringstream out;
  out.precision(17);
  if (shape == "Triangle") out << "Triangle " << p[0] << ' ' << p[1] << ' ' << p[3];
  else if (shape == "Trapezoid") out << "Trapezoid " << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << p[3];
  else if (shape == "Ramp") out << "Ramp " << p[0] << ' ' << p[3];
  else if (shape == "Points") {
    std::uniform_real_distribution<double> m(0.0, 1.0);
    for (double v : p) out << '(' << v << ", " << m(rng) << ") ";
  } else if (shape == "Gaussian") out << "Gaussian " << p[1] << ' ' << 0.05 * w + 0.2 * w * (p[2] - lo) / w;
  else if (shape == "Bell") out << "Bell " << p[1] << ' ' << 0.1 * w + 0.1 * w * (p[3] - lo) / w << ' ' << 2.0;
  else if (shape == "Sigmoid") out << "Sigmoid " << p[1] << ' ' << (rng() % 2 ? 1 : -1) * 8.0 / w;
  else if (shape == "GaussianProduct") out << "GaussianProduct " << p[1] << ' ' << 0.1 * w << ' ' << p[2] << ' ' << 0.15 * w;
  else if (shape == "PiShape") out << "PiShape " << p[0] << ' ' << p[1] << ' ' << p[2] << ' ' << p[3];
  else if (shape == "SShape") out << "SShape " << p[0] << ' ' << p[3];
  else if (shape == "ZShape") out << "ZShape " << p[0] << ' ' << p[3];
  else if (shape == "Cosine") out << "Cosine " << p[1] << ' ' << 0.3 * w;
  else if (shape == "Spike") out << "Spike " << p[1] << ' ' << 0.5 * w;
  else if (shape == "SigmoidProduct") out << "SigmoidProduct " << p[0] << ' ' << 20.0 / w << ' ' << -20.0 / w << ' ' << p[3];
  else if (shape == "singleton") out << p[1];
  return out.str();
}

std::string generate(const Style& s, unsigned seed) {
  std::mt19937 rng(seed);
  std::ostringstream f;
  f.precision(17);
  f << "FUNCTION_BLOCK generated\nVAR_INPUT\n";
  for (int i = 0; i < s.inputs; ++i) f << "  x" << i << " : REAL;\n";
  f << "END_VAR\nVAR_OUTPUT\n  y : REAL;\nEND_VAR\n";
  for (int i = 0; i < s.inputs; ++i) {
    f << "FUZZIFY x" << i << "\n  RANGE := (0 .. " << 10 * (i + 1) << ");\n";
    for (int t = 0; t < 4; ++t)
      f << "  TERM t" << t << " := " << shape_text(rng, s.input_shapes[(t + i) % s.input_shapes.size()], 0, 10.0 * (i + 1)) << ";\n";
    f << "END_FUZZIFY\n";
  }
  f << "DEFUZZIFY y\n  RANGE := (-2 .. 3);\n";
  for (int t = 0; t < 5; ++t) f << "  TERM o" << t << " := " << shape_text(rng, s.output_shapes[t % s.output_shapes.size()], -2, 3) << ";\n";
  f << "  METHOD : " << s.method << ";\n  ACCU : " << s.accu << ";\n  DEFAULT := nan;\nEND_DEFUZZIFY\n";
  f << "RULEBLOCK rules\n  AND : " << s.and_norm << ";\n  OR : " << s.or_norm << ";\n  ACT : " << s.act << ";\n";
  static const char* kHedges[] = {"", "very ", "somewhat ", "extremely ", "seldom ", "not "};
  std::uniform_real_distribution<double> weight(0.2, 1.0);
  for (int r = 0; r < s.rules; ++r) {
    f << "  RULE " << r + 1 << " : IF ";
    const int terms = 1 + static_cast<int>(rng() % s.inputs);
    for (int k = 0; k < terms; ++k) {
      if (k > 0) f << (rng() % 3 ? " AND " : " OR ");
      f << 'x' << (k + r) % s.inputs << " IS " << (s.hedges ? kHedges[rng() % 6] : "") << 't' << rng() % 4;
    }
    f << " THEN y IS o" << rng() % 5;
    if (rng() % 2) f << " WITH " << weight(rng);
    f << ";\n";
  }
  f << "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return f.str();
}

TEST(FuzzyliteComparison, PiecewiseLinearMinMaxCentroid) {
  const Style s{{"Triangle", "Trapezoid", "Points", "Ramp"}, {"Triangle", "Trapezoid", "Points"}, "COG", "MIN", "MAX", "MIN", "MAX", 2, 12, false};
  compare_with_fuzzylite(generate(s, 11), "pl_min_max_cog", kCases, 101);
}

TEST(FuzzyliteComparison, PiecewiseLinearProductSumBisector) {
  const Style s{{"Triangle", "Trapezoid", "Ramp"}, {"Triangle", "Trapezoid", "Points"}, "COA", "PROD", "ASUM", "PROD", "UnboundedSum", 3, 15, false};
  compare_with_fuzzylite(generate(s, 12), "pl_prod_sum_coa", kCases, 102);
}

TEST(FuzzyliteComparison, SmoothShapesAdaptiveIntegration) {
  const Style s{{"Gaussian", "Bell", "Sigmoid", "PiShape", "SShape", "ZShape"},
                {"Gaussian", "Bell", "GaussianProduct", "Cosine", "SigmoidProduct", "Spike"},
                "COG", "MIN", "MAX", "MIN", "ASUM", 2, 10, false};
  compare_with_fuzzylite(generate(s, 13), "smooth_cog", kCases, 103);
}

TEST(FuzzyliteComparison, HedgesAndOtherNorms) {
  const Style s{{"Triangle", "Gaussian", "Trapezoid", "Bell"}, {"Triangle", "Gaussian", "Trapezoid"}, "COG", "EPROD", "HSUM", "HPROD", "ESUM", 3, 14, true};
  compare_with_fuzzylite(generate(s, 14), "hedges_einstein_hamacher", kCases, 104);
  const Style b{{"Triangle", "Ramp", "Points"}, {"Triangle", "Trapezoid"}, "COG", "BDIF", "BSUM", "MIN", "BSUM", 2, 12, true};
  compare_with_fuzzylite(generate(b, 15), "bounded_norms", kCases, 105);
}

TEST(FuzzyliteComparison, SingletonOutputs) {
  const Style s{{"Triangle", "Trapezoid", "Gaussian"}, {"singleton"}, "COGS", "MIN", "MAX", "MIN", "UnboundedSum", 2, 12, false};
  compare_with_fuzzylite(generate(s, 16), "singletons_cogs", kCases, 106);
  const Style w{{"Triangle", "Trapezoid"}, {"singleton"}, "COGSS", "PROD", "MAX", "MIN", "UnboundedSum", 2, 8, false};
  compare_with_fuzzylite(generate(w, 17), "singletons_weighted_sum", kCases, 107);
}

// ---- Chained knowledge bases ------------------------------------------------------------
// Outputs read in later rules' antecedents (forward chaining, thesis F2), as fuzzylite
// reads them: the activation degree of the term in the output's aggregated set so far.
// Three outputs over two rule blocks, rules in a random order (so some read an output
// before any rule concluded on it, and some read an output a later rule concludes on),
// with hedges and NOT on inputs and outputs alike, rule weights, and per output its own
// defuzzifier and ACCU.

struct ChainStyle {
  std::vector<std::string> input_shapes;
  std::vector<std::string> output_shapes;
  std::vector<std::string> methods;  // per output, cycled
  std::vector<std::string> accus;    // per output, cycled
  std::string and_norm, or_norm, act;
  int rules;
  std::vector<std::string> activations = {};  // per rule block, cycled ("" or none: general)
};

std::string generate_chained(const ChainStyle& s, unsigned seed) {
  std::mt19937 rng(seed);
  constexpr int kInputs = 3, kOutputs = 3;
  std::ostringstream f;
  f.precision(17);
  f << "FUNCTION_BLOCK chained\nVAR_INPUT\n";
  for (int i = 0; i < kInputs; ++i) f << "  x" << i << " : REAL;\n";
  f << "END_VAR\nVAR_OUTPUT\n";
  for (int o = 0; o < kOutputs; ++o) f << "  y" << o << " : REAL;\n";
  f << "END_VAR\n";
  for (int i = 0; i < kInputs; ++i) {
    f << "FUZZIFY x" << i << "\n  RANGE := (0 .. " << 10 * (i + 1) << ");\n";
    for (int t = 0; t < 4; ++t)
      f << "  TERM t" << t << " := " << shape_text(rng, s.input_shapes[(t + i) % s.input_shapes.size()], 0, 10.0 * (i + 1)) << ";\n";
    f << "END_FUZZIFY\n";
  }
  for (int o = 0; o < kOutputs; ++o) {
    f << "DEFUZZIFY y" << o << "\n  RANGE := (-2 .. 3);\n";
    for (int t = 0; t < 4; ++t)
      f << "  TERM o" << t << " := " << shape_text(rng, s.output_shapes[(t + o) % s.output_shapes.size()], -2, 3) << ";\n";
    f << "  METHOD : " << s.methods[o % s.methods.size()] << ";\n  ACCU : " << s.accus[o % s.accus.size()]
      << ";\n  DEFAULT := nan;\nEND_DEFUZZIFY\n";
  }
  static const char* kHedges[] = {"", "", "very ", "somewhat ", "extremely ", "seldom ", "not "};
  std::uniform_real_distribution<double> weight(0.2, 1.0);
  int number = 0;
  for (int block = 0; block < 2; ++block) {
    f << "RULEBLOCK b" << block << "\n  AND : " << s.and_norm << ";\n  OR : " << s.or_norm << ";\n  ACT : " << s.act
      << ";\n";
    if (!s.activations.empty() && !s.activations[block % s.activations.size()].empty()) {
      f << "  // frameplan: activation " << s.activations[block % s.activations.size()] << "\n";
    }
    for (int r = 0; r < s.rules / 2; ++r) {
      f << "  RULE " << ++number << " : IF ";
      const int props = 1 + static_cast<int>(rng() % 3);
      const int concludes = static_cast<int>(rng() % kOutputs);
      for (int k = 0; k < props; ++k) {
        if (k > 0) f << (rng() % 3 ? " AND " : " OR ");
        // Inputs mostly; an output (any, its own included) in one proposition of three.
        if (rng() % 3 == 0) {
          f << 'y' << rng() % kOutputs << " IS " << kHedges[rng() % 7] << 'o' << rng() % 4;
        } else {
          f << 'x' << rng() % kInputs << " IS " << kHedges[rng() % 7] << 't' << rng() % 4;
        }
      }
      f << " THEN y" << concludes << " IS o" << rng() % 4;
      if (rng() % 2) f << " WITH " << weight(rng);
      f << ";\n";
    }
    f << "END_RULEBLOCK\n";
  }
  f << "END_FUNCTION_BLOCK\n";
  return f.str();
}

TEST(FuzzyliteComparison, ChainedOutputsCentroidAndBisector) {
  const ChainStyle s{{"Triangle", "Trapezoid", "Points", "Ramp"}, {"Triangle", "Trapezoid", "Points"},
                     {"COG", "COA"}, {"MAX", "UnboundedSum", "NSUM"}, "MIN", "MAX", "MIN", 24};
  for (unsigned seed : {21u, 22u, 23u}) {
    compare_with_fuzzylite(generate_chained(s, seed), "chained_cog_coa_" + std::to_string(seed), kCases, 300 + seed);
  }
}

TEST(FuzzyliteComparison, ChainedOutputsMaxima) {
  const ChainStyle s{{"Triangle", "Trapezoid", "Points"}, {"Triangle", "Trapezoid", "Points"},
                     {"MM", "LM", "RM"}, {"MAX"}, "MIN", "MAX", "MIN", 20};
  for (unsigned seed : {31u, 32u, 33u}) {
    compare_with_fuzzylite(generate_chained(s, seed), "chained_maxima_" + std::to_string(seed), kCases, 300 + seed);
  }
}

TEST(FuzzyliteComparison, ChainedOutputsOtherNormsAndSmoothShapes) {
  const ChainStyle s{{"Gaussian", "Bell", "Triangle", "Sigmoid"}, {"Gaussian", "Triangle", "Bell"},
                     {"COG"}, {"ASUM", "MAX"}, "PROD", "ASUM", "PROD", 20};
  compare_with_fuzzylite(generate_chained(s, 41), "chained_prod_smooth", kCases, 341);
  const ChainStyle e{{"Triangle", "Trapezoid"}, {"Triangle", "Trapezoid"}, {"COG", "COA"}, {"ESUM", "BSUM"},
                     "EPROD", "HSUM", "BDIF", 20};
  compare_with_fuzzylite(generate_chained(e, 42), "chained_einstein_bounded", kCases, 342);
}

// fuzzylite's rule-block activation methods, chained and not, against fuzzylite with the
// same method set on its rule blocks.
TEST(FuzzyliteComparison, ActivationMethods) {
  const std::vector<std::vector<std::string>> methods = {
      {"first 2", "last 3 0.2"}, {"highest 3", "lowest 2"}, {"proportional", "threshold >= 0.3"},
      {"threshold < 0.6", "first 1 0.5"}, {"threshold != 0.5", "highest 1"}};
  unsigned seed = 60;
  for (const auto& m : methods) {
    ChainStyle s{{"Triangle", "Gaussian", "Bell"}, {"Triangle", "Gaussian"}, {"COG", "COA"}, {"MAX", "ASUM"},
                 "MIN", "MAX", "MIN", 20, m};
    const std::string fcl = generate_chained(s, ++seed);
    const KnowledgeBase kb = read_fcl(fcl, "activation");
    ASSERT_EQ(kb.rule_blocks[0].activation, read_fcl(write_fcl(kb)).rule_blocks[0].activation) << m[0];
    compare_with_fuzzylite(fcl, "activation_" + m[0] + "_" + m[1], kCases, 400 + seed);
  }
}

TEST(FuzzyliteComparison, ChainedSingletonOutputs) {
  const ChainStyle s{{"Triangle", "Trapezoid", "Gaussian"}, {"singleton"}, {"COGS"}, {"UnboundedSum"},
                     "MIN", "MAX", "MIN", 20};
  compare_with_fuzzylite(generate_chained(s, 51), "chained_singletons", kCases, 351);
}

// ---- The other tools' formats: FLL and FIS -----------------------------------------------

// fuzzylite's exporters print 3 decimals by default; at 17 the text holds its numbers.
struct FullPrecision {
  int saved = fl::fuzzylite::decimals();
  FullPrecision() { fl::fuzzylite::setDecimals(17); }
  ~FullPrecision() { fl::fuzzylite::setDecimals(saved); }
};
// Each knowledge base written by us and read by fuzzylite's importer, and written by
// fuzzylite's exporter and read by us, evaluates as fuzzylite evaluates it (1e-5 of each
// output's range); our write of our read of our write is the same text.

void check_fll(const KnowledgeBase& kb, const std::string& label) {
  const std::string ours = write_fll(kb);
  const KnowledgeBase back = read_fll(ours, label + ".fll");
  EXPECT_EQ(write_fll(back), ours) << label;
  std::unique_ptr<fl::Engine> imported(fl::FllImporter().fromString(ours));
  compare_engines(back, imported.get(), label + " (ours -> fuzzylite's FllImporter)", kCases / 4, 500);
  std::unique_ptr<fl::Engine> from_fcl(fl::FclImporter().fromString(write_fcl(kb)));
  compare_engines(kb, from_fcl.get(), label + " (FCL)", 1, 1);  // sets fuzzylite's activations as kb's
  std::string theirs;
  {
    FullPrecision full;
    theirs = fl::FllExporter().toString(from_fcl.get());
  }
  compare_engines(read_fll(theirs, label + " (fuzzylite's FllExporter)"), from_fcl.get(),
                  label + " (fuzzylite's FllExporter -> ours)", kCases / 4, 501);
}

TEST(FuzzyliteFormats, FllReadsAndWritesAsFuzzylite) {
  const ChainStyle chained{{"Triangle", "Gaussian", "Bell", "Points"}, {"Triangle", "Trapezoid", "Points"},
                           {"COG", "COA", "MM"}, {"MAX", "ASUM"}, "MIN", "MAX", "MIN", 16, {"general", "highest 2"}};
  check_fll(read_fcl(generate_chained(chained, 71), "chained"), "fll_chained");
  const Style hedges{{"Triangle", "Gaussian", "Trapezoid", "Bell"}, {"Triangle", "Gaussian", "Trapezoid"}, "COG",
                     "EPROD", "HSUM", "HPROD", "ESUM", 3, 14, true};
  check_fll(read_fcl(generate(hedges, 72), "hedges"), "fll_hedges");
  const Style singletons{{"Triangle", "Trapezoid", "Gaussian"}, {"singleton"}, "COGS", "MIN", "MAX", "MIN",
                         "UnboundedSum", 2, 12, false};
  check_fll(read_fcl(generate(singletons, 73), "singletons"), "fll_singletons");
  for (const char* name : {"shadows", "shading", "physics"}) {
    const std::string file = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/knowledge/" + name + ".fcl";
    check_fll(read_fcl_file(file), std::string("fll_") + name);
  }
}

// FIS says flat AND or OR rules of input terms (with NOT), one set of methods.
std::string generate_fis_style(unsigned seed, const std::string& method, const std::string& and_norm,
                               const std::string& or_norm, const std::string& act, const std::string& accu) {
  std::mt19937 rng(seed);
  static const char* kShapes[] = {"Triangle", "Trapezoid", "Gaussian", "Bell", "Sigmoid", "PiShape", "SShape", "ZShape",
                                  "GaussianProduct", "SigmoidProduct"};
  std::ostringstream f;
  f.precision(17);
  f << "FUNCTION_BLOCK fis\nVAR_INPUT\n  x0 : REAL;\n  x1 : REAL;\n  x2 : REAL;\nEND_VAR\nVAR_OUTPUT\n  y0 : REAL;\n  y1 : REAL;\nEND_VAR\n";
  for (int i = 0; i < 3; ++i) {
    f << "FUZZIFY x" << i << "\n  RANGE := (0 .. " << 10 * (i + 1) << ");\n";
    for (int t = 0; t < 3; ++t) f << "  TERM t" << t << " := " << shape_text(rng, kShapes[(t + 3 * i) % 10], 0, 10.0 * (i + 1)) << ";\n";
    f << "END_FUZZIFY\n";
  }
  for (int o = 0; o < 2; ++o) {
    f << "DEFUZZIFY y" << o << "\n  RANGE := (-2 .. 3);\n";
    for (int t = 0; t < 3; ++t) f << "  TERM o" << t << " := " << shape_text(rng, t % 2 ? "Triangle" : "Trapezoid", -2, 3) << ";\n";
    f << "  METHOD : " << method << ";\n  ACCU : " << accu << ";\n  DEFAULT := nan;\nEND_DEFUZZIFY\n";
  }
  f << "RULEBLOCK rules\n  AND : " << and_norm << ";\n  OR : " << or_norm << ";\n  ACT : " << act << ";\n";
  std::uniform_real_distribution<double> weight(0.2, 1.0);
  for (int r = 0; r < 12; ++r) {
    f << "  RULE " << r + 1 << " : IF ";
    const bool use_or = rng() % 3 == 0;
    int props = 0;
    for (int i = 0; i < 3; ++i) {
      if (rng() % 3 == 0 && !(i == 2 && props == 0)) continue;
      if (props++ > 0) f << (use_or ? " OR " : " AND ");
      f << 'x' << i << " IS " << (rng() % 5 == 0 ? "NOT " : "") << 't' << rng() % 3;
    }
    const unsigned first = rng() % 2;
    f << " THEN y" << first << " IS o" << rng() % 3;
    if (first == 0 && rng() % 2) f << ", y1 IS o" << rng() % 3;
    if (rng() % 2) f << " WITH " << weight(rng);
    f << ";\n";
  }
  f << "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
  return f.str();
}

void check_fis(const KnowledgeBase& kb, const std::string& label) {
  const std::string ours = write_fis(kb);
  const KnowledgeBase back = read_fis(ours, label + ".fis");
  EXPECT_EQ(write_fis(back), ours) << label;
  // fuzzylite's FisImporter rounds numbers to its decimals() (3 by default) as it reads.
  std::unique_ptr<fl::Engine> imported;
  {
    FullPrecision full;
    imported.reset(fl::FisImporter().fromString(ours));
  }
  compare_engines(back, imported.get(), label + " (ours -> fuzzylite's FisImporter)", kCases / 4, 600);
  std::unique_ptr<fl::Engine> from_fcl(fl::FclImporter().fromString(write_fcl(kb)));
  std::string theirs;
  {
    FullPrecision full;
    theirs = fl::FisExporter().toString(from_fcl.get());
  }
  compare_engines(read_fis(theirs, label + " (fuzzylite's FisExporter)"), from_fcl.get(),
                  label + " (fuzzylite's FisExporter -> ours)", kCases / 4, 601);
}

TEST(FuzzyliteFormats, FisReadsAndWritesAsFuzzylite) {
  unsigned seed = 80;
  for (const auto& [method, a, o, act, accu] :
       std::vector<std::tuple<std::string, std::string, std::string, std::string, std::string>>{
           {"COG", "MIN", "MAX", "MIN", "MAX"},
           {"COA", "PROD", "ASUM", "PROD", "ASUM"},
           {"MM", "MIN", "MAX", "MIN", "MAX"},
           {"LM", "MIN", "MAX", "PROD", "MAX"},
           {"RM", "PROD", "MAX", "MIN", "UnboundedSum"}}) {
    const std::string fcl = generate_fis_style(++seed, method, a, o, act, accu);
    check_fis(read_fcl(fcl, "fis"), "fis_" + method + "_" + a);
  }
}

TEST(FuzzyliteFormats, WhatAFormatCannotSayIsNamed) {
  // NOT of a compound condition: fuzzylite's 'not' is a hedge.
  const KnowledgeBase notted = read_fcl(
      "FUNCTION_BLOCK n VAR_INPUT x : REAL; y : REAL; END_VAR VAR_OUTPUT z : REAL; END_VAR\n"
      "FUZZIFY x RANGE := (0 .. 1); TERM a := Ramp 0 1; END_FUZZIFY FUZZIFY y RANGE := (0 .. 1); TERM b := Ramp 0 1; END_FUZZIFY\n"
      "DEFUZZIFY z RANGE := (0 .. 1); TERM c := Triangle 0 0.5 1; METHOD : COG; END_DEFUZZIFY\n"
      "RULEBLOCK r RULE 1 : IF NOT (x IS a AND y IS b) THEN z IS c; END_RULEBLOCK END_FUNCTION_BLOCK",
      "not.fcl");
  EXPECT_THROW(write_fll(notted), InputError);
  EXPECT_THROW(write_fis(notted), InputError);
  // A chained knowledge base is no FIS; a Ramp is no MATLAB membership function.
  const ChainStyle chained{{"Triangle"}, {"Triangle"}, {"COG"}, {"MAX"}, "MIN", "MAX", "MIN", 8};
  EXPECT_THROW(write_fis(read_fcl(generate_chained(chained, 90), "c")), InputError);
  // Bad files name the place.
  try {
    read_fll("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5\n", "bad.fll");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4) << e.what();
    EXPECT_NE(std::string(e.what()).find("Triangle takes 3 parameters"), std::string::npos) << e.what();
  }
  try {
    read_fll("Engine: e\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
             "OutputVariable: z\n  range: 0 1\n  term: c Triangle 0 0.5 1\nRuleBlock: r\n"
             "  rule: if x is a then z is c\n  rule: if x is b then z is c\n",
             "bad.fll");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 10) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown term 'b'"), std::string::npos) << e.what();
  }
  try {
    read_fis("[System]\nName='s'\nType='mamdani'\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=1\n"
             "MF1='a':'trimf',[0 0.5]\n", "bad.fis");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 8) << e.what();
    EXPECT_NE(std::string(e.what()).find("trimf takes 3 parameters"), std::string::npos) << e.what();
  }
}

// ---- The thesis knowledge bases ---------------------------------------------------------

TEST(FuzzyliteComparison, EveryThesisKnowledgeBase) {
  const std::filesystem::path dir = std::filesystem::path(FRAMEPLAN_SOURCE_DIR) / "data" / "knowledge";
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir)) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() == ".fcl") files.push_back(entry.path());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no knowledge bases yet: " << (dir / "*.fcl").string() << " is empty";
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    const KnowledgeBase kb = read_fcl_file(file.string());
    compare_with_fuzzylite(write_fcl(kb), file.string(), kCases, 200);
  }
}

// The knowledge bases `frameplan tune` wrote, as written: fuzzylite reads the files unchanged.
TEST(FuzzyliteComparison, EveryShippedTunedKnowledgeBase) {
  const std::filesystem::path root = std::filesystem::path(FRAMEPLAN_SOURCE_DIR) / "data" / "tuned";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.path().extension() == ".fcl") files.push_back(entry.path());
  }
  ASSERT_FALSE(files.empty()) << root;
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    std::ifstream in(file);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    compare_with_fuzzylite(text, file.string(), kCases, 300);
  }
}

}  // namespace
}  // namespace frameplan::fuzzy
