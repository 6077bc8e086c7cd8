// The thesis's knowledge bases (data/knowledge/*.fcl) against the selections the thesis
// states: every crisp condition of Tables T4.2-T4.13 and every step of the transition
// scenarios X-SH-fwd, X-SH-rev, X-SQ, X-LI, X-RR, X-PH, X-PA and X-PP (CLAIMS IDs), as
// tables in data/knowledge/expectations/*.json, one file per subsystem.
//
// A row's facts may list several values for a fact; every combination must select the
// row's variant: the output term with the highest membership at the crisp (centroid)
// value, ahead of the runner-up by kMinMargin; expected null means no rule fires. Where
// CLAIMS.md notes a slip, the row's `reading` says which reading it takes (and failure
// messages print it). The row's `rule` must be the strongest rule fired, so a row cannot
// pass by another rule's accident. fuzzylite 6, the peer, must agree on every case.
// Scenarios run forwards and then backwards on one engine (the thesis: "the experiment
// can be repeated in reverse order").
//
// The facts, their terms and every choice behind the files: data/knowledge/README.md.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <ostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <fl/Headers.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/knowledge_base.h"

namespace frameplan::fuzzy {
namespace {

using nlohmann::json;

// The winner's membership at the crisp value must beat the runner-up's by this much: no
// expected selection may hang on a near tie (the tables' closest case is 0.58 vs 0.42).
constexpr double kMinMargin = 0.1;
// Our exact centroid against fuzzylite's, which samples 100 points over the output range
// (4 or 5 units wide here): sampling error stays well below this.
constexpr double kPeerTolerance = 1e-2;
// The same facts must give the same crisp value whatever was evaluated before.
constexpr double kReplayTolerance = 1e-12;

const std::string kKnowledgeDir = FRAMEPLAN_SOURCE_DIR "/data/knowledge";

// The contract the rest of frameplan depends on (docs/design.md, the knowledge-base README).
struct Subsystem {
  std::string name;                  // file stem and output variable
  std::vector<std::string> axis;     // output terms, in order along the axis (0, 1, ...)
  std::vector<std::string> catalog;  // every variant id of the subsystem
  std::string table;                 // the crisp table the rules transcribe
  int rule_count = 0;                // rules in the thesis's fuzzified rule set (F5)
  std::vector<std::pair<std::string, int>> scenarios;  // id, number of steps (CLAIMS)
};

// gtest prints a parameter with this (not as bytes).
void PrintTo(const Subsystem& s, std::ostream* os) { *os << s.name; }

const std::vector<Subsystem>& subsystems() {
  static const std::vector<Subsystem> kSubsystems = {
      {"shadows",
       {"shadow_map", "chan_durand", "octree_sse"},
       {"depth_fail", "shadow_map", "mccool", "chan_durand", "thakur", "octree_sse", "none"},
       "T4.2",
       5,
       {{"X-SH-fwd", 5}, {"X-SH-rev", 5}}},
      {"shading",
       {"low", "medium", "high", "very_high"},
       {"low", "medium", "high", "very_high"},
       "T4.4",
       4,
       {{"X-SQ", 5}}},
      {"illumination", {"low", "high"}, {"low", "high"}, "T4.6", 2, {{"X-LI", 3}}},
      {"reflection",
       {"low", "medium", "high"},
       {"low", "medium", "high"},
       "T4.8",
       3,
       {{"X-RR", 4}}},
      {"physics",
       {"off", "low", "high", "very_high"},
       {"off", "low", "high", "very_high"},
       "T4.9",
       4,
       {{"X-PH", 4}}},
      {"particles",
       {"low", "medium", "high", "very_high"},
       {"low", "medium", "high", "very_high"},
       "T4.11",
       4,
       {{"X-PA", 4}}},
      {"post", {"low", "medium", "high"}, {"low", "medium", "high"}, "T4.13", 3, {{"X-PP", 4}}},
  };
  return kSubsystems;
}

// The fact vocabulary of data/knowledge/README.md.
const std::set<std::string>& fact_names() {
  static const std::set<std::string> kFacts = {
      "light_nature",    "dynamic_lights",        "lights",       "caster_distance",
      "objects",         "particle_count",        "gpu_load",     "cpu_load",
      "cpu_can_help",    "others_need_resources", "higher_overburdens", "smoothness_drop"};
  return kFacts;
}

std::string fcl_path(const Subsystem& s) { return kKnowledgeDir + "/" + s.name + ".fcl"; }

json load_expectations(const Subsystem& s) {
  const std::string path = kKnowledgeDir + "/expectations/" + s.name + ".json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return json::parse(in);
}

// One evaluation: the facts by name, the selection and why.
struct Case {
  std::vector<std::pair<std::string, double>> facts;
  std::string describe() const {
    std::ostringstream out;
    for (const auto& [name, value] : facts) out << name << "=" << value << " ";
    return out.str();
  }
};

// Every combination of the values of a row's facts (a number, or a list to sweep).
std::vector<Case> expand(const json& facts) {
  std::vector<Case> cases(1);
  for (const auto& [name, value] : facts.items()) {
    std::vector<double> values;
    if (value.is_array()) {
      for (const auto& v : value) values.push_back(v.get<double>());
    } else {
      values.push_back(value.get<double>());
    }
    std::vector<Case> next;
    for (const Case& c : cases) {
      for (double v : values) {
        Case grown = c;
        grown.facts.emplace_back(name, v);
        next.push_back(std::move(grown));
      }
    }
    cases = std::move(next);
  }
  return cases;
}

struct Outcome {
  double crisp = std::nan("");
  std::string chosen;  // empty: no rule fired
  double margin = 0.0;
};

Outcome evaluate(Engine& engine, const std::string& output, const Case& c) {
  for (const auto& [name, value] : c.facts) engine.set_input(name, value);
  engine.process();
  Outcome o;
  o.crisp = engine.output(output);
  o.chosen = std::string(engine.chosen_term(output));
  if (!std::isnan(o.crisp)) {
    o.margin = engine.choose_term(static_cast<std::size_t>(engine.output_index(output)), o.crisp)
                   .margin;
  }
  return o;
}

// fuzzylite 6 on the same file: the peer.
Outcome evaluate_peer(fl::Engine& engine, const std::string& output, const Case& c) {
  for (const auto& [name, value] : c.facts) engine.getInputVariable(name)->setValue(value);
  engine.process();
  const fl::OutputVariable* out = engine.getOutputVariable(output);
  Outcome o;
  o.crisp = out->getValue();
  if (std::isnan(o.crisp)) return o;
  double best = -1.0;
  for (const fl::Term* term : out->terms()) {
    const double m = term->membership(o.crisp);
    if (m > best) {
      best = m;
      o.chosen = term->getName();
    }
  }
  return o;
}

// The strongest firing strength among the rules, and the tagged rule's.
std::pair<double, double> rule_strengths(const Engine& engine, const Case& c, int rule) {
  std::vector<double> inputs(engine.input_count(), std::nan(""));
  for (const auto& [name, value] : c.facts) {
    inputs[static_cast<std::size_t>(engine.input_index(name))] = value;
  }
  const Explanation why = engine.explain(inputs.data());
  double strongest = 0.0;
  double tagged = -1.0;
  for (const RuleExplanation& r : why.rules) {
    strongest = std::max(strongest, r.strength);
    if (r.number == rule) tagged = r.strength;
  }
  return {strongest, tagged};
}

std::string row_context(const Subsystem& s, const json& row) {
  std::string text = s.name + ".json " + row.value("claim", std::string("?")) + ": " +
                     row.value("condition", std::string());
  if (row.contains("reading")) text += "\n  reading: " + row["reading"].get<std::string>();
  return text;
}

// Checks one row (all its combinations) against our engine and the peer.
void check_row(const Subsystem& s, Engine& engine, fl::Engine& peer, const json& row) {
  SCOPED_TRACE(row_context(s, row));
  ASSERT_TRUE(row.contains("facts") && row["facts"].is_object());
  ASSERT_TRUE(row.contains("expected"));
  const bool none_expected = row["expected"].is_null();
  const std::string expected = none_expected ? "" : row["expected"].get<std::string>();
  if (!none_expected) {
    ASSERT_NE(std::find(s.axis.begin(), s.axis.end(), expected), s.axis.end())
        << "expected '" << expected << "' is not an output term of " << s.name;
  }
  // Every input of the file is given, and nothing else.
  std::set<std::string> given;
  for (const auto& [name, value] : row["facts"].items()) given.insert(name);
  std::set<std::string> inputs;
  for (std::size_t i = 0; i < engine.input_count(); ++i) inputs.insert(engine.input_name(i));
  ASSERT_EQ(given, inputs) << "a row must give every input of " << s.name << ".fcl";

  for (const Case& c : expand(row["facts"])) {
    SCOPED_TRACE(c.describe());
    const Outcome ours = evaluate(engine, s.name, c);
    const Outcome theirs = evaluate_peer(peer, s.name, c);
    if (none_expected) {
      EXPECT_TRUE(std::isnan(ours.crisp)) << "expected no rule to fire; got " << ours.chosen
                                          << " (crisp " << ours.crisp << ")";
      EXPECT_TRUE(std::isnan(theirs.crisp)) << "fuzzylite: " << theirs.crisp;
      continue;
    }
    EXPECT_EQ(ours.chosen, expected) << "crisp " << ours.crisp;
    EXPECT_GE(ours.margin, kMinMargin) << "selection " << ours.chosen << " at " << ours.crisp;
    EXPECT_EQ(theirs.chosen, expected) << "fuzzylite, crisp " << theirs.crisp;
    EXPECT_NEAR(ours.crisp, theirs.crisp, kPeerTolerance) << "ours vs fuzzylite";
    if (row.contains("rule")) {
      const int rule = row["rule"].get<int>();
      const auto [strongest, tagged] = rule_strengths(engine, c, rule);
      EXPECT_GT(tagged, 0.0) << "rule " << rule << " does not fire";
      EXPECT_GE(tagged, strongest) << "rule " << rule << " is not the strongest rule fired";
    }
  }
}

class KnowledgeBaseTest : public testing::TestWithParam<Subsystem> {
 protected:
  void SetUp() override {
    const Subsystem& s = GetParam();
    kb_ = read_fcl_file(fcl_path(s));
    engine_ = std::make_unique<Engine>(Engine::compile(kb_));
    peer_.reset(fl::FclImporter().fromFile(fcl_path(s)));
    std::string status;
    ASSERT_TRUE(peer_->isReady(&status)) << "fuzzylite: " << status;
    expectations_ = load_expectations(s);
    ASSERT_EQ(expectations_.value("output", std::string()), s.name);
    ASSERT_EQ(expectations_.value("knowledge_base", std::string()), s.name + ".fcl");
  }

  KnowledgeBase kb_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<fl::Engine> peer_;
  json expectations_;
};

// The output is named as the subsystem, its terms are catalog variant ids, and each
// term peaks at its axis position (the order the blends of fired rules rely on).
TEST_P(KnowledgeBaseTest, OutputIsTheSubsystemWithVariantTermsInAxisOrder) {
  const Subsystem& s = GetParam();
  ASSERT_EQ(kb_.outputs.size(), 1u);
  const OutputVariable& out = kb_.outputs[0];
  EXPECT_EQ(out.name, s.name);
  EXPECT_EQ(out.method, Defuzzifier::kCentroid);
  ASSERT_EQ(out.terms.size(), s.axis.size());
  for (std::size_t i = 0; i < s.axis.size(); ++i) {
    SCOPED_TRACE(s.axis[i]);
    EXPECT_EQ(out.terms[i].name, s.axis[i]);
    EXPECT_NE(std::find(s.catalog.begin(), s.catalog.end(), out.terms[i].name), s.catalog.end());
    const double position = static_cast<double>(i);
    EXPECT_DOUBLE_EQ(membership(out.terms[i], position), 1.0);
    for (std::size_t j = 0; j < s.axis.size(); ++j) {
      if (j != i) {
        EXPECT_DOUBLE_EQ(membership(out.terms[j], position), 0.0) << s.axis[j];
      }
    }
  }
}

// The thesis's rule count, numbered 1..n, and every output term concluded by some rule.
TEST_P(KnowledgeBaseTest, TranscribesEveryThesisRuleAndConcludesEveryTerm) {
  const Subsystem& s = GetParam();
  ASSERT_EQ(kb_.rule_blocks.size(), 1u);
  const RuleBlock& block = kb_.rule_blocks[0];
  ASSERT_EQ(static_cast<int>(block.rules.size()), s.rule_count);
  std::set<std::string> concluded;
  for (std::size_t i = 0; i < block.rules.size(); ++i) {
    EXPECT_EQ(block.rules[i].number, static_cast<int>(i) + 1);
    EXPECT_DOUBLE_EQ(block.rules[i].weight, 1.0);
    for (const Conclusion& c : block.rules[i].conclusions) {
      EXPECT_EQ(c.variable, s.name);
      concluded.insert(c.term);
    }
  }
  EXPECT_EQ(concluded, std::set<std::string>(s.axis.begin(), s.axis.end()));
  // No rule fired: no selection (README choice 18), not a guessed variant.
  EXPECT_TRUE(std::isnan(kb_.outputs[0].default_value));
  EXPECT_FALSE(kb_.outputs[0].lock_previous);
}

TEST_P(KnowledgeBaseTest, RowsSelectTheThesisVariant) {
  const Subsystem& s = GetParam();
  ASSERT_TRUE(expectations_["rows"].is_array());
  for (const json& row : expectations_["rows"]) check_row(s, *engine_, *peer_, row);
}

TEST_P(KnowledgeBaseTest, ScenarioStepsSelectTheThesisVariant) {
  const Subsystem& s = GetParam();
  ASSERT_TRUE(expectations_["scenarios"].is_array());
  for (const json& scenario : expectations_["scenarios"]) {
    SCOPED_TRACE(scenario.value("id", std::string("?")));
    for (const json& step : scenario["steps"]) check_row(s, *engine_, *peer_, step);
  }
}

// Forwards, then in reverse order, on one engine: each step selects the same variant with
// the same crisp value, so no step's outcome depends on the steps before it.
TEST_P(KnowledgeBaseTest, ScenariosHoldInReverseOrder) {
  const Subsystem& s = GetParam();
  for (const json& scenario : expectations_["scenarios"]) {
    SCOPED_TRACE(scenario.value("id", std::string("?")));
    std::vector<Case> steps;
    for (const json& step : scenario["steps"]) {
      const std::vector<Case> cases = expand(step["facts"]);
      ASSERT_EQ(cases.size(), 1u) << "a scenario step is one situation";
      steps.push_back(cases[0]);
    }
    std::vector<Outcome> forward;
    for (const Case& c : steps) forward.push_back(evaluate(*engine_, s.name, c));
    for (std::size_t k = steps.size(); k-- > 0;) {
      SCOPED_TRACE("step " + std::to_string(k + 1) + " in reverse");
      const Outcome back = evaluate(*engine_, s.name, steps[k]);
      const json& step = scenario["steps"][k];
      EXPECT_EQ(back.chosen, step["expected"].get<std::string>());
      EXPECT_EQ(back.chosen, forward[k].chosen);
      EXPECT_NEAR(back.crisp, forward[k].crisp, kReplayTolerance);
    }
  }
}

// The tables cover the thesis: every rule of the subsystem's crisp table has a row, and
// every scenario has all its steps, numbered as CLAIMS.md numbers them.
TEST_P(KnowledgeBaseTest, TablesCoverEveryConditionAndEveryStep) {
  const Subsystem& s = GetParam();
  std::set<int> rules_with_rows;
  for (const json& row : expectations_["rows"]) {
    if (row.value("claim", std::string()) == s.table && row.contains("rule")) {
      rules_with_rows.insert(row["rule"].get<int>());
    }
  }
  for (int rule = 1; rule <= s.rule_count; ++rule) {
    EXPECT_TRUE(rules_with_rows.count(rule)) << s.table << ": no row for rule " << rule;
  }
  std::map<std::string, int> steps;
  for (const json& scenario : expectations_["scenarios"]) {
    const std::string id = scenario.value("id", std::string());
    int k = 0;
    for (const json& step : scenario["steps"]) {
      ++k;
      EXPECT_EQ(step.value("claim", std::string()), id + " step " + std::to_string(k));
    }
    steps[id] = k;
  }
  EXPECT_EQ(steps, (std::map<std::string, int>(s.scenarios.begin(), s.scenarios.end())));
}

INSTANTIATE_TEST_SUITE_P(Thesis, KnowledgeBaseTest, testing::ValuesIn(subsystems()),
                         [](const testing::TestParamInfo<Subsystem>& info) {
                           return info.param.name;
                         });

// Facts come from the README's vocabulary, and a fact means the same in every file: the
// same range and terms wherever it appears (`lights` excepted: its cut-points are the
// subsystem's, 8 for shading, 50 for illumination, 15 for post).
TEST(KnowledgeBases, FactsShareOneVocabularyAndOneMeaning) {
  std::map<std::string, std::pair<std::string, const InputVariable*>> first_seen;
  std::vector<KnowledgeBase> kbs;
  for (const Subsystem& s : subsystems()) kbs.push_back(read_fcl_file(fcl_path(s)));
  for (const KnowledgeBase& kb : kbs) {
    for (const InputVariable& in : kb.inputs) {
      SCOPED_TRACE(kb.name + "." + in.name);
      EXPECT_TRUE(fact_names().count(in.name)) << "not in data/knowledge/README.md";
      if (in.name == "lights") continue;
      const auto [it, inserted] = first_seen.emplace(in.name, std::make_pair(kb.name, &in));
      if (inserted) continue;
      const InputVariable& other = *it->second.second;
      SCOPED_TRACE("against " + it->second.first);
      EXPECT_EQ(in.minimum, other.minimum);
      EXPECT_EQ(in.maximum, other.maximum);
      ASSERT_EQ(in.terms.size(), other.terms.size());
      for (std::size_t t = 0; t < in.terms.size(); ++t) {
        EXPECT_EQ(in.terms[t].name, other.terms[t].name);
        EXPECT_EQ(in.terms[t].shape, other.terms[t].shape);
        EXPECT_EQ(in.terms[t].parameters, other.terms[t].parameters);
      }
    }
  }
}

}  // namespace
}  // namespace frameplan::fuzzy
