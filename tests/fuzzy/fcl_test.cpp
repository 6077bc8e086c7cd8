// The FCL reader and writer: the round trip, FCL that fuzzylite 6 writes, and one test per
// kind of error (each names file, line and column and what was expected).
#include <cmath>
#include <random>

#include <fl/Headers.h>
#include <gtest/gtest.h>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/fcl.h"

namespace frameplan::fuzzy {
namespace {

constexpr const char* kEverything = R"FCL(
(* Every feature of the reader, and comments of every style. *)
FUNCTION_BLOCK everything   // trailing comment
VAR_INPUT
  x : REAL;
  z : REAL;
END_VAR
VAR_OUTPUT
  y : REAL;
  w : REAL;
  s : REAL;
END_VAR
/* a C comment */
FUZZIFY x
  RANGE := (0 .. 10);
  TERM tri := Triangle 0 2 4;
  TERM tri_h := Triangle 1 3 5 0.5;
  TERM trap := Trapezoid 2 3 5 7;
  TERM rect := Rectangle 4 6;
  TERM ramp := Ramp 6 9;
  TERM gauss := Gaussian 5 1.5;
  TERM gp := GaussianProduct 3 1 6 2;
  TERM bell := Bell 5 2 3;
  TERM sig := Sigmoid 5 2;
  TERM sd := SigmoidDifference 2 4 4 8;
  TERM sp := SigmoidProduct 2 4 -4 8;
  TERM ss := SShape 1 6;
  TERM zs := ZShape 3 8;
  TERM pis := PiShape 1 3 6 9;
  TERM cosine := Cosine 5 4;
  TERM conc := Concave 4 6;
  TERM spike := Spike 5 3;
  TERM pts := (0, 0) (2.5, 1) (10, 0.25);
  TERM one := 5;
  TERM jtri := trian 0 5 10;   # jFuzzyLogic's names
  TERM jbell := gbell 2 3 5;
  TERM jsig := sigm 2 5;
END_FUZZIFY
FUZZIFY z
  RANGE := (-1 .. 1);
  TERM neg := Ramp 0 -1;
  TERM pos := Ramp 0 1;
END_FUZZIFY
DEFUZZIFY y
  RANGE := (0 .. 1);
  TERM lo := Triangle 0 0 0.5;
  TERM mid := Trapezoid 0.2 0.4 0.6 0.8;
  TERM hi := (0.5, 0) (1, 1);
  METHOD : COA;
  ACCU : BSUM;
  DEFAULT := 0.5 | NC;
  LOCK : RANGE;
END_DEFUZZIFY
DEFUZZIFY w
  RANGE := (0 .. 1);
  TERM g := Gaussian 0.3 0.1;
  TERM h := Bell 0.7 0.1 2;
  METHOD : COG;
  DEFAULT := nan;
END_DEFUZZIFY
DEFUZZIFY s
  RANGE := (0 .. 10);
  TERM a := 1;
  TERM b := 9;
  METHOD : COGS;
  ACCU : UMAX;
END_DEFUZZIFY
RULEBLOCK first
  AND : PROD;
  OR : ASUM;
  ACT : MIN;
  RULE 1 : IF x IS very tri AND z IS somewhat pos THEN y IS lo WITH 0.75;
  RULE 2 : IF (x IS trap OR x IS extremely gauss) AND NOT z IS neg THEN y IS mid;
  RULE 3 : IF x IS not seldom ramp or (x IS pts and z IS pos) then y IS hi, s IS b;
  RULE 4 : IF NOT (x IS one OR x IS rect) THEN s IS a
  RULE 5 : IF x IS jtri AND x IS jbell AND x IS jsig THEN w IS g;
END_RULEBLOCK
RULEBLOCK second
  AND : EPROD;
  OR : HSUM;
  ACT : PROD;
  RULE 1 : IF x IS sd OR x IS sp OR x IS ss OR x IS zs THEN w IS h;
  RULE 2 : IF x IS pis AND x IS cosine AND x IS conc AND x IS spike AND x IS bell THEN w IS g WITH 0.5;
  RULE 3 : IF x IS gp AND x IS sig AND x IS tri_h THEN w IS h;
END_RULEBLOCK
END_FUNCTION_BLOCK
)FCL";

TEST(Fcl, ReadsEveryFeature) {
  const KnowledgeBase kb = read_fcl(kEverything, "everything.fcl");
  EXPECT_EQ(kb.name, "everything");
  ASSERT_EQ(kb.inputs.size(), 2u);
  EXPECT_EQ(kb.inputs[0].terms.size(), 22u);
  const Term& jbell = kb.inputs[0].terms[20];
  EXPECT_EQ(jbell.shape, TermShape::kBell);
  EXPECT_EQ(jbell.parameters, (std::vector<double>{5, 2, 3}));  // center width slope
  EXPECT_EQ(kb.inputs[0].terms[1].height, 0.5);
  EXPECT_EQ(kb.inputs[0].terms[18].shape, TermShape::kSingleton);
  const OutputVariable& y = kb.outputs[0];
  EXPECT_EQ(y.method, Defuzzifier::kBisector);
  EXPECT_EQ(y.accumulation, SNorm::kBoundedSum);
  EXPECT_EQ(y.default_value, 0.5);
  EXPECT_TRUE(y.lock_previous);
  EXPECT_TRUE(y.lock_range);
  EXPECT_TRUE(std::isnan(kb.outputs[1].default_value));
  ASSERT_EQ(kb.rule_blocks.size(), 2u);
  EXPECT_EQ(kb.rule_blocks[0].conjunction, TNorm::kAlgebraicProduct);
  EXPECT_EQ(kb.rule_blocks[1].disjunction, SNorm::kHamacherSum);
  EXPECT_EQ(kb.rule_blocks[0].rules[0].weight, 0.75);
  EXPECT_EQ(kb.rule_blocks[0].rules[2].conclusions.size(), 2u);
  EXPECT_EQ(format_rule(kb.rule_blocks[0].rules[1]),
            "if (x is trap or x is extremely gauss) and z is not neg then y is mid");
  EXPECT_EQ(format_rule(kb.rule_blocks[0].rules[3]), "if not (x is one or x is rect) then s is a");
}

TEST(Fcl, RoundTripGivesTheSameEngine) {
  const KnowledgeBase kb = read_fcl(kEverything, "everything.fcl");
  const std::string written = write_fcl(kb);
  const KnowledgeBase again = read_fcl(written, "written.fcl");
  EXPECT_EQ(write_fcl(again), written);
  Engine a = Engine::compile(kb), b = Engine::compile(again);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-1, 11), uz(-1.2, 1.2);
  for (int i = 0; i < 500; ++i) {
    const double in[2] = {ux(rng), uz(rng)};
    double oa[3], ob[3];
    a.evaluate(in, oa);
    b.evaluate(in, ob);
    for (int o = 0; o < 3; ++o) {
      if (std::isnan(oa[o])) {
        EXPECT_TRUE(std::isnan(ob[o]));
      } else {
        EXPECT_EQ(oa[o], ob[o]) << o << " at " << in[0] << ", " << in[1];  // bit for bit
      }
    }
  }
}

// FCL as fuzzylite 6 writes it: every term shape it writes, every norm and defuzzifier.
TEST(Fcl, ReadsWhatFuzzyliteWrites) {
  fl::Engine engine("fl");
  auto* in = new fl::InputVariable("x", 0, 10);
  in->addTerm(new fl::Triangle("tri", 0, 1, 2));
  in->addTerm(new fl::Triangle("tri_h", 0, 1, 2, 0.5));
  in->addTerm(new fl::Trapezoid("trap", 0, 1, 2, 3));
  in->addTerm(new fl::Rectangle("rect", 1, 2));
  in->addTerm(new fl::Ramp("ramp", 1, 2));
  in->addTerm(new fl::Gaussian("gauss", 1, 2));
  in->addTerm(new fl::GaussianProduct("gp", 1, 2, 3, 4));
  in->addTerm(new fl::Bell("bell", 1, 2, 3));
  in->addTerm(new fl::Sigmoid("sig", 1, 2));
  in->addTerm(new fl::SigmoidDifference("sd", 1, 2, 3, 4));
  in->addTerm(new fl::SigmoidProduct("sp", 1, 2, 3, 4));
  in->addTerm(new fl::SShape("ss", 1, 2));
  in->addTerm(new fl::ZShape("zs", 1, 2));
  in->addTerm(new fl::PiShape("pi", 1, 2, 3, 4));
  in->addTerm(new fl::Cosine("cos", 1, 2));
  in->addTerm(new fl::Concave("conc", 1, 2));
  in->addTerm(new fl::Spike("spike", 1, 2));
  in->addTerm(new fl::Discrete("disc", {{0, 0}, {1, 1}, {2, 0.5}}));
  engine.addInputVariable(in);
  const char* defuzzifiers[] = {"Centroid", "Bisector", "MeanOfMaximum", "SmallestOfMaximum", "LargestOfMaximum"};
  const char* snorms[] = {"Maximum", "AlgebraicSum", "BoundedSum", "DrasticSum", "EinsteinSum",
                          "HamacherSum", "NilpotentMaximum", "NormalizedSum", "UnboundedSum"};
  for (int i = 0; i < 9; ++i) {
    auto* out = new fl::OutputVariable("y" + std::to_string(i), 0, 1);
    out->setAggregation(fl::FactoryManager::instance()->snorm()->constructObject(snorms[i]));
    out->setDefuzzifier(fl::FactoryManager::instance()->defuzzifier()->constructObject(defuzzifiers[i % 5]));
    out->setDefaultValue(i % 2 ? fl::nan : 0.25);
    out->setLockPreviousValue(i == 3);
    out->addTerm(new fl::Triangle("a", 0, 0.5, 1));
    engine.addOutputVariable(out);
  }
  auto* singles = new fl::OutputVariable("s", 0, 1);
  singles->setDefuzzifier(new fl::WeightedAverage);
  singles->addTerm(new fl::Constant("p", 0.2));
  singles->addTerm(new fl::Constant("q", 0.8));
  engine.addOutputVariable(singles);
  const char* tnorms[] = {"Minimum", "AlgebraicProduct", "BoundedDifference", "DrasticProduct",
                          "EinsteinProduct", "HamacherProduct", "NilpotentMinimum"};
  for (int i = 0; i < 7; ++i) {
    auto* rb = new fl::RuleBlock("rb" + std::to_string(i));
    rb->setConjunction(fl::FactoryManager::instance()->tnorm()->constructObject(tnorms[i]));
    rb->setDisjunction(fl::FactoryManager::instance()->snorm()->constructObject(snorms[i]));
    rb->setImplication(fl::FactoryManager::instance()->tnorm()->constructObject(tnorms[i]));
    rb->setActivation(new fl::General);
    rb->addRule(fl::Rule::parse("if x is very tri and x is not trap or x is somewhat gauss then y" +
                                    std::to_string(i) + " is a with 0.5",
                                &engine));
    rb->addRule(fl::Rule::parse("if x is extremely disc or x is seldom spike then s is q", &engine));
    engine.addRuleBlock(rb);
  }
  const std::string fcl = fl::FclExporter().toString(&engine);
  const KnowledgeBase kb = read_fcl(fcl, "fuzzylite.fcl");
  ASSERT_EQ(kb.inputs[0].terms.size(), 18u);
  ASSERT_EQ(kb.outputs.size(), 10u);
  ASSERT_EQ(kb.rule_blocks.size(), 7u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(kb.rule_blocks[i].conjunction, static_cast<TNorm>(i));
    EXPECT_EQ(kb.rule_blocks[i].implication, static_cast<TNorm>(i));
    EXPECT_EQ(kb.rule_blocks[i].disjunction, static_cast<SNorm>(i));
  }
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(kb.outputs[i].accumulation, static_cast<SNorm>(i)) << i;
    EXPECT_EQ(kb.outputs[i].method, static_cast<Defuzzifier>(i % 5)) << i;
  }
  EXPECT_TRUE(kb.outputs[3].lock_previous);
  EXPECT_EQ(kb.outputs[9].method, Defuzzifier::kWeightedAverage);
  // Every term means the same (fuzzylite writes 3 decimals; the parameters here are exact).
  for (std::size_t t = 0; t < kb.inputs[0].terms.size(); ++t) {
    const fl::Term* theirs = in->getTerm(t);
    for (double x = 0; x <= 10; x += 0.0625) {
      EXPECT_NEAR(membership(kb.inputs[0].terms[t], x), theirs->membership(x), 1e-6)
          << theirs->getName() << " at " << x;
    }
  }
}

TEST(Fcl, FuzzyliteReadsWhatWeWrite) {
  // NOT over a compound condition ("not (a or b)") is ours alone: fuzzylite 6 reads NOT
  // only as a hedge ("x is not a"). Without that rule, fuzzylite loads every rule we write.
  // (fuzzylite also rejects term names that are its function names, such as pi or cos;
  // kEverything avoids them.)
  std::string text = kEverything;
  const std::string rule4 = "  RULE 4 : IF NOT (x IS one OR x IS rect) THEN s IS a\n";
  ASSERT_NE(text.find(rule4), std::string::npos);
  text.erase(text.find(rule4), rule4.size());
  const std::string written = write_fcl(read_fcl(text));
  std::unique_ptr<fl::Engine> theirs(fl::FclImporter().fromString(written));
  EXPECT_EQ(theirs->numberOfInputVariables(), 2u);
  EXPECT_EQ(theirs->numberOfOutputVariables(), 3u);
  EXPECT_EQ(theirs->getInputVariable("x")->numberOfTerms(), 22u);
  ASSERT_EQ(theirs->numberOfRuleBlocks(), 2u);
  EXPECT_EQ(theirs->getRuleBlock(0)->numberOfRules(), 4u);
  for (std::size_t b = 0; b < 2; ++b) {
    for (std::size_t r = 0; r < theirs->getRuleBlock(b)->numberOfRules(); ++r) {
      EXPECT_TRUE(theirs->getRuleBlock(b)->getRule(r)->isLoaded()) << theirs->getRuleBlock(b)->getRule(r)->getText();
    }
  }
}

// ---- Errors: one test per kind; each names file, line, column and what was expected. ----

struct ErrorCase {
  std::string fcl;
  int line;
  int column;
  std::string says;
};

void expect_error(const ErrorCase& c) {
  try {
    read_fcl(c.fcl, "bad.fcl");
    ADD_FAILURE() << "no error for:\n" << c.fcl;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.fcl");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.column(), c.column) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.fcl:" + std::to_string(c.line) + ":" + std::to_string(c.column) + ": ", 0),
              0u)
        << e.what();
  }
}

// A valid knowledge base with one line replaced by `line4` (at line 4) or `rule` (line 7).
std::string with(const std::string& fuzzify_term, const std::string& rule, const std::string& range = "0 .. 1") {
  return "FUNCTION_BLOCK e\nVAR_INPUT x : REAL; END_VAR\nVAR_OUTPUT y : REAL; END_VAR\n"
         "FUZZIFY x RANGE := (" + range + "); " + fuzzify_term + " END_FUZZIFY\n"
         "DEFUZZIFY y RANGE := (0 .. 1); TERM a := Triangle 0 0.5 1; END_DEFUZZIFY\n"
         "RULEBLOCK r\n" + rule + "\nEND_RULEBLOCK\nEND_FUNCTION_BLOCK\n";
}
const std::string kTerm = "TERM lo := Ramp 1 0;";

TEST(FclErrors, UnknownTerm) { expect_error({with(kTerm, "RULE 1 : IF x IS high THEN y IS a;"), 7, 13, "unknown term 'high'"}); }
TEST(FclErrors, UnknownConclusionTerm) { expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN y IS b;"), 7, 26, "unknown term 'b'"}); }
TEST(FclErrors, UndefinedVariable) { expect_error({with(kTerm, "RULE 1 : IF q IS lo THEN y IS a;"), 7, 13, "undefined variable 'q'"}); }
TEST(FclErrors, UndefinedFuzzifyVariable) {
  expect_error({"FUNCTION_BLOCK e\nVAR_INPUT x : REAL; END_VAR\nFUZZIFY q RANGE := (0 .. 1); END_FUZZIFY\n", 3, 9,
                "undefined variable 'q'"});
}
TEST(FclErrors, DuplicateVariable) {
  expect_error({"FUNCTION_BLOCK e\nVAR_INPUT x : REAL;\n x : REAL; END_VAR\n", 3, 2, "duplicate variable 'x'"});
}
TEST(FclErrors, DuplicateTerm) {
  expect_error({with("TERM lo := Ramp 1 0; TERM lo := Ramp 0 1;", "RULE 1 : IF x IS lo THEN y IS a;"), 4, 51,
                "duplicate term 'lo'"});
}
TEST(FclErrors, DuplicateRuleNumber) {
  expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN y IS a; RULE 1 : IF x IS lo THEN y IS a;"), 7, 39,
                "duplicate rule number 1"});
}
TEST(FclErrors, EmptyRange) { expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN y IS a;", "1 .. 1"), 4, 11, "RANGE is empty"}); }
TEST(FclErrors, InvertedRange) { expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN y IS a;", "2 .. 1"), 4, 11, "RANGE is inverted"}); }
TEST(FclErrors, UnbalancedParenthesesMissingClose) {
  expect_error({with(kTerm, "RULE 1 : IF (x IS lo THEN y IS a;"), 7, 22, "unbalanced parentheses: expected ')'"});
}
TEST(FclErrors, UnbalancedParenthesesExtraClose) {
  expect_error({with(kTerm, "RULE 1 : IF x IS lo) THEN y IS a;"), 7, 20, "unbalanced parentheses: ')' without"});
}
TEST(FclErrors, TermParametersOutOfOrder) {
  expect_error({with("TERM lo := Triangle 0.5 0.2 1;", "RULE 1 : IF x IS lo THEN y IS a;"), 4, 30,
                "vertices must be in order"});
}
TEST(FclErrors, WrongParameterCount) {
  expect_error({with("TERM lo := Trapezoid 0 1;", "RULE 1 : IF x IS lo THEN y IS a;"), 4, 41, "Trapezoid takes 4 parameters"});
}
TEST(FclErrors, UnknownShape) {
  expect_error({with("TERM lo := Blob 0 1;", "RULE 1 : IF x IS lo THEN y IS a;"), 4, 41, "unknown term shape 'Blob'"});
}
TEST(FclErrors, MissingSemicolon) {
  expect_error({with("TERM lo := Ramp 1 0 END_FUZZIFY", "RULE 1 : IF x IS lo THEN y IS a;"), 4, 50, "expected ';'"});
}
TEST(FclErrors, UnknownNorm) { expect_error({with(kTerm, "AND : FOO;"), 7, 7, "unknown t-norm 'FOO'"}); }
TEST(FclErrors, MissingThen) { expect_error({with(kTerm, "RULE 1 : IF x IS lo y IS a;"), 7, 21, "expected THEN"}); }
TEST(FclErrors, RuleWeightOutOfRange) {
  expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN y IS a WITH 1.5;"), 7, 38, "rule weight must lie in [0, 1]"});
}
TEST(FclErrors, InputAsConclusion) {
  expect_error({with(kTerm, "RULE 1 : IF x IS lo THEN x IS lo;"), 7, 26, "is an input"});
}
TEST(FclErrors, UnterminatedComment) {
  expect_error({"FUNCTION_BLOCK e\n(* never closed\nVAR_INPUT x : REAL; END_VAR\n", 2, 1, "unterminated comment"});
}
TEST(FclErrors, MissingEndFunctionBlock) {
  expect_error({"FUNCTION_BLOCK e\nVAR_INPUT x : REAL; END_VAR\n", 3, 1, "expected END_FUNCTION_BLOCK"});
}
TEST(FclErrors, MissingFuzzifyBlock) {
  expect_error({"FUNCTION_BLOCK e\nVAR_INPUT x : REAL; END_VAR\nEND_FUNCTION_BLOCK\n", 2, 11, "has no FUZZIFY block"});
}
TEST(FclErrors, FileThatCannotBeOpened) {
  try {
    read_fcl_file("/nonexistent/kb.fcl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/kb.fcl");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace frameplan::fuzzy
