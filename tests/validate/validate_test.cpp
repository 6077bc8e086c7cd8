#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_json.h"
#include "frameplan/validate/crossovers.h"
#include "frameplan/validate/replay.h"
#include "frameplan/validate/report.h"
#include "frameplan/validate/rule_analysis.h"
#include "frameplan/validate/scenario.h"

namespace frameplan::validate {
namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";

// A models file with only the base frame: 0.5 ms + 2e-6 ms per light-pixel.
model::ModelsFile base_models() {
  model::ModelsFile m;
  m.machine_key = "test";
  model::VariantModel v;
  v.variant = "frame.base";
  v.fit.status = model::FitResult::Status::kOk;
  v.fit.terms = {model::parse_basis_term("1"), model::parse_basis_term("lights*pixels")};
  v.fit.theta = {0.5, 2e-6};
  v.fit.covariance = {0, 0, 0, 0};
  v.fit.degrees_of_freedom = 10;
  m.variants["frame.base"] = v;
  return m;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("frameplan_validate_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(Scenarios, EveryThesisScenarioIsShipped) {
  const auto all = load_scenarios(kData + "/scenarios");
  std::set<std::string> ids;
  for (const auto& s : all) ids.insert(s.id);
  for (const char* id : {"X-SH-fwd", "X-SH-rev", "X-SQ", "X-LI", "X-RR", "X-PH", "X-PA", "X-PP"}) {
    EXPECT_EQ(ids.count(id), 1u) << id;
  }
}

// A level over budget and one under it: without the asymmetric hysteresis of the closed
// loop the rules alternate between them every evaluation (high frees no load, low frees
// it, the rules go back up). With it the loop steps down once and holds.
TEST(Replay, ClosedLoopHoldsOffAStepBackUpToALevelJustLeft) {
  std::vector<Scenario> scenarios;
  for (const Scenario& s : load_scenarios(kData + "/scenarios")) {
    if (s.id == "X-LI") scenarios.push_back(s);
  }
  ASSERT_EQ(scenarios.size(), 1u);
  model::ModelsFile models;
  models.machine_key = "test";
  auto constant = [](const char* variant, double ms, bool on_base) {
    model::VariantModel v;
    v.variant = variant;
    v.on_base = on_base;
    v.fit.status = model::FitResult::Status::kOk;
    v.fit.terms = {model::parse_basis_term("1")};
    v.fit.theta = {ms};
    v.fit.covariance = {0};
    v.fit.degrees_of_freedom = 10;
    return v;
  };
  models.variants["frame.base"] = constant("frame.base", 5.0, false);
  models.variants["illumination.low"] = constant("illumination.low", 1.0, true);    // 6 ms: within 60 FPS
  models.variants["illumination.high"] = constant("illumination.high", 25.0, true);  // 30 ms: over it
  ReplayOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models = &models;
  const ReplayReport r = replay(scenarios, o);
  EXPECT_EQ(r.oscillations, 0);
  int held = 0;
  for (const auto& st : r.scenarios.at(0).steps) {
    held += st.model.held_back;
    EXPECT_LE(st.model.switches, 1) << st.claim;
    if (st.model.held_back > 0) {
      EXPECT_EQ(st.model.selection, "low") << st.claim;
    }
  }
  EXPECT_GT(held, 0);  // the rules did ask to go back up, and were held off
}

TEST(Replay, ThesisFactsReproduceEveryStepForwardAndReverse) {
  const auto scenarios = load_scenarios(kData + "/scenarios");
  const model::ModelsFile models = base_models();
  ReplayOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models = &models;
  const ReplayReport r = replay(scenarios, o);
  int steps = 0;
  for (const auto& s : scenarios) steps += static_cast<int>(s.steps.size());
  EXPECT_EQ(r.steps, 2 * steps);
  EXPECT_EQ(r.failed, 0);
  EXPECT_EQ(r.verified, r.steps);
  EXPECT_EQ(r.oscillations, 0);  // hysteresis on
  for (const auto& s : r.scenarios) {
    for (const auto& st : s.steps) {
      EXPECT_TRUE(st.model.available);
      EXPECT_TRUE(st.thesis_match) << s.id << " " << st.claim;
    }
  }
}

TEST_F(TempDir, AWrongExpectationFailsTheVerification) {
  std::ofstream(dir_ / "x.json") << R"({"id": "X-T", "subsystem": "shadows",
    "base": {"resolution": [64, 36], "effects": {"shadows": "auto"}},
    "steps": [{"claim": "X-T step 1", "scene": {"lights": {"static": 0, "dynamic": 10},
               "caster_distance": 80}, "expected": "chan_durand"}]})";
  const model::ModelsFile models = base_models();
  ReplayOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models = &models;
  const ReplayReport r = replay(load_scenarios(dir_.string()), o);
  EXPECT_EQ(r.failed, 2);  // forward and reverse: T4.2 says shadow mapping here
  EXPECT_EQ(r.scenarios[0].steps[0].thesis_selection, "shadow_map");
}

TEST_F(TempDir, BadScenarioNamesTheJsonPath) {
  std::ofstream(dir_ / "x.json") << R"({"id": "X-T", "subsystem": "shading",
    "steps": [{"claim": "a", "expected": "ultra"}]})";
  try {
    load_scenario((dir_ / "x.json").string());
    FAIL();
  } catch (const scene::SpecError& e) {
    EXPECT_EQ(e.json_path(), "steps[0].expected") << e.what();
  }
  std::ofstream(dir_ / "y.json") << R"({"id": "X-T", "subsystem": "shading",
    "steps": [{"claim": "a", "expected": "low", "scene": {"lights": {"dynamic": -1}}}]})";
  try {
    load_scenario((dir_ / "y.json").string());
    FAIL();
  } catch (const scene::SpecError& e) {
    EXPECT_EQ(e.json_path(), "steps[0].scene.lights.dynamic") << e.what();
  }
}

TEST_F(TempDir, RealModeMeasuresTheBaseFrame) {
  std::ofstream(dir_ / "x.json") << R"({"id": "X-T", "subsystem": "shading",
    "base": {"resolution": [64, 36], "mesh": "car", "effects": {"shading": "auto"}},
    "steps": [{"claim": "s1", "scene": {"lights": {"static": 0, "dynamic": 1}},
               "thesis_facts": {"gpu_load": 0.4, "others_need_resources": 0,
                                "higher_overburdens": 0}, "expected": "very_high"}]})";
  ReplayOptions o;
  o.mode = Mode::kReal;
  o.kb_dir = kData + "/knowledge";
  o.evaluations_per_step = 3;
  const ReplayReport r = replay(load_scenarios(dir_.string()), o);
  ASSERT_EQ(r.steps, 2);
  const StepResult& st = r.scenarios[0].steps[0];
  EXPECT_TRUE(st.real.available);
  EXPECT_FALSE(st.model.available);
  EXPECT_GT(st.real.facts.at("gpu_load"), 0);  // from a measured base frame
  EXPECT_EQ(r.failed, 0);
}

TEST_F(TempDir, ReportIsWrittenAsMarkdownAndHtml) {
  const auto scenarios = load_scenarios(kData + "/scenarios");
  const model::ModelsFile models = base_models();
  ReplayOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models = &models;
  const ReplayReport r = replay(scenarios, o);
  write_report(r, {}, {"test machine", "model", "models.json", "rev", nullptr, "", {}, "", nullptr, "", ""},
               (dir_ / "out").string());
  std::ifstream md(dir_ / "out/report.md"), html(dir_ / "out/index.html");
  std::stringstream a, b;
  a << md.rdbuf();
  b << html.rdbuf();
  EXPECT_NE(a.str().find("## X-SQ (shading)"), std::string::npos);
  EXPECT_NE(b.str().find("<table>"), std::string::npos);
  EXPECT_NE(b.str().find("X-SH-rev"), std::string::npos);
}

TEST(RuleAnalysis, FindsTheThesisGapsAndItsOwnNonMonotonicShadowRule) {
  const auto all = analyze_rules(kData + "/knowledge", {"shadows", "shading"});
  ASSERT_EQ(all.size(), 2u);
  const RuleAnalysis& shadows = all[0];
  const RuleAnalysis& shading = all[1];
  EXPECT_EQ(shadows.points, 2 * 21 * 6);  // light_nature x every light count x distance
  // The shipped shadow rules fill the thesis's 1-2 light gap (data/knowledge/README.md).
  EXPECT_EQ(shadows.gaps, 0);
  // T4.2 itself: from 13 to 14 dynamic lights with far casters shadow mapping gives way to
  // Chan & Durand, a higher-quality algorithm for more lights.
  EXPECT_GT(shadows.monotonicity, 0);
  // Shading rules 3 and 4 leave e.g. 8 lights with nothing overburdened uncovered.
  EXPECT_GT(shading.gaps, 0);
  bool gap_example = false;
  for (const auto& f : shading.examples) gap_example |= f.kind == "gap";
  EXPECT_TRUE(gap_example);
}

TEST(Crossovers, FromTheShippedModels) {
  const model::ModelsFile m = model::read_models_file(kData + "/models/default.json");
  scene::SceneSpec base;
  base.width = 640;
  base.height = 360;
  const CrossoverTable t = shadow_crossovers(m, base, 20);
  ASSERT_GE(t.variants.size(), 2u);
  ASSERT_EQ(t.frame_ms.size(), 20u);
  for (const auto& row : t.frame_ms) {
    for (double ms : row) EXPECT_GT(ms, 0);
  }
  // Every crossover is a real change of order between consecutive light counts.
  for (const Crossover& x : t.crossovers) {
    ASSERT_GE(x.lights, 2);
    EXPECT_NE(x.slower_before, x.faster_after);
  }
}

TEST(LoadFacts, ThresholdsFollowDecisionEight) {
  const auto f = load_facts(20, 5, 40, 1000.0 / 60);
  EXPECT_NEAR(f.at("gpu_load"), 1.2, 1e-12);
  EXPECT_EQ(f.at("others_need_resources"), 1);
  EXPECT_EQ(f.at("cpu_can_help"), 1);
  EXPECT_EQ(f.at("higher_overburdens"), 1);
  EXPECT_EQ(f.at("smoothness_drop"), 1);  // 40 ms: below 30 FPS (C13)
  const auto g = load_facts(5, 15, 10, 1000.0 / 60);
  EXPECT_EQ(g.at("others_need_resources"), 0);
  EXPECT_EQ(g.at("cpu_can_help"), 0);
  EXPECT_EQ(g.at("higher_overburdens"), 0);
  EXPECT_EQ(g.at("smoothness_drop"), 0);
}

}  // namespace
}  // namespace frameplan::validate
