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
#include <memory>
#include <random>
#include <sstream>

#include <fl/Headers.h>
#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kCases = 40;  // sanitizers run ~10x slower; keep the suite fast
#else
constexpr int kCases = 400;
#endif
constexpr int kFuzzyliteResolution = 100000;
constexpr double kTolerance = 1e-5;  // of each output's range

void compare_with_fuzzylite(const std::string& fcl, const std::string& label, int cases, unsigned seed) {
  KnowledgeBase kb = read_fcl(fcl, label);
  const std::string written = write_fcl(kb);
  for (OutputVariable& o : kb.outputs) {
    if (o.terms.front().shape == TermShape::kSingleton) o.accumulation = SNorm::kUnboundedSum;
  }
  Engine ours = Engine::compile(kb);
  std::unique_ptr<fl::Engine> theirs(fl::FclImporter().fromString(written));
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

}  // namespace
}  // namespace frameplan::fuzzy
