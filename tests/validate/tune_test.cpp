// Re-tuned knowledge bases (validate/tune.h) on this machine's shipped models and
// measurements: gap-free and monotonic on the analysis grid, the best fit on scenes held out
// of the tuning, thresholds that rest on the measured frames, and the facts they read from
// the fact database (decide.h) and the replay (replay.h).
#include "frameplan/validate/tune.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/validate/decide.h"
#include "frameplan/validate/replay.h"
#include "frameplan/validate/scenario.h"
#include "frameplan/validate/tables_data.h"
#include "../skip_under_sanitizers.h"

namespace frameplan::validate {
namespace {

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";
const std::string kMachine = "6aec72d885c7b916";  // the machine with shipped held-out measurements

class Tune : public ::testing::Test {
 protected:
  // Under the sanitizers only the tests that exercise the fact database, the replay and
  // the rule analysis on the tuned files run (the suite's set-up tunes every subsystem).
  void SetUp() override {
    static const std::set<std::string> kept = {"TunedKnowledgeBasesHaveNoGapsAndNoMonotonicityViolations",
                                               "DecideGivesEachLevelsLoadFromTheModels",
                                               "ReplayJudgesTheTunedBesideTheThesissOnTheSameFrames"};
    if (kUnderSanitizers && kept.count(::testing::UnitTest::GetInstance()->current_test_info()->name()) == 0) {
      GTEST_SKIP() << "release build only: the kept tests cover this code under the sanitizers";
    }
    if (tuned_ == nullptr) Prepare();
  }
  static void Prepare() {
    models_file_ = kData + "/models/" + kMachine + ".json";
    models_ = new model::ModelsFile(model::read_models_file(models_file_));
    measured_ = new MeasuredFrames();
    for (const char* csv : {"reference.csv", "held_out.csv"}) {
      measured_->add(load_measurements_csv(kData + "/perf/" + kMachine + "/" + csv));
    }
    dir_ = new std::string((std::filesystem::temp_directory_path() /
                            ("frameplan_tune_test_" + std::to_string(std::random_device{}())))
                               .string());
    TuneOptions o;
    o.thesis_kb_dir = kData + "/knowledge";
    o.models = models_;
    o.models_file = models_file_;
    o.measured = measured_;
    o.measured_source = "the shipped measurements";
    tuned_ = new std::vector<TunedKnowledgeBase>(tune(o));
    write_tuned(*tuned_, *dir_);
  }
  static void TearDownTestSuite() {
    if (dir_ == nullptr) return;
    std::filesystem::remove_all(*dir_);
    delete tuned_;
    delete dir_;
    delete measured_;
    delete models_;
  }
  static inline std::string models_file_;
  static inline model::ModelsFile* models_ = nullptr;
  static inline MeasuredFrames* measured_ = nullptr;
  static inline std::string* dir_ = nullptr;
  static inline std::vector<TunedKnowledgeBase>* tuned_ = nullptr;
};

std::vector<std::string> all_names() {
  std::vector<std::string> out;
  for (scene::Subsystem s : scene::kAllSubsystems) out.emplace_back(scene::subsystem_name(s));
  return out;
}

TEST_F(Tune, WritesOneKnowledgeBasePerSubsystemWithTheThesissOutputTerms) {
  ASSERT_EQ(tuned_->size(), scene::kAllSubsystems.size());
  for (const std::string& name : all_names()) {
    const fuzzy::Selector thesis = fuzzy::Selector::load(kData + "/knowledge", {name});
    const fuzzy::Selector tuned = fuzzy::Selector::load(*dir_, {name});
    std::vector<std::string> a = thesis.variants(name), b = tuned.variants(name);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << name;
    // One load fact per level above the lowest (and light_nature for the shadows' static level).
    for (const std::string& fact : tuned.facts_needed(name)) {
      EXPECT_TRUE(fact.rfind("load_at_", 0) == 0 || fact == "light_nature") << name << ": " << fact;
    }
  }
}

TEST_F(Tune, TunedKnowledgeBasesHaveNoGapsAndNoMonotonicityViolations) {
  for (const RuleAnalysis& a : analyze_rules(*dir_, all_names())) {
    EXPECT_GT(a.points, 0) << a.subsystem;
    EXPECT_EQ(a.gaps, 0) << a.subsystem;
    EXPECT_EQ(a.monotonicity, 0) << a.subsystem;
  }
}

// On scenes none of which was tuned on, the tuned knowledge bases select the best fit
// (measured where the held-out measurements have the scene) on at least 95% of them, and
// on at least 90% in each subsystem; the thesis's fall well short on the same grid. What
// the tuned ones miss is the models' error off the tuning grid (a frame predicted within
// the budget that measured over it): with the models as the judge they miss nothing
// (TuneWithoutMeasurements below).
TEST_F(Tune, SelectsTheBestFitOnAtLeast95PercentOfTheHeldOutGrid) {
  int tuned_agree = 0, thesis_agree = 0, scenes = 0, measured = 0;
  for (scene::Subsystem s : scene::kAllSubsystems) {
    const std::vector<scene::SceneSpec> grid = held_out_grid(s);
    const BestFitAgreement t = best_fit_agreement(*dir_, *models_, models_file_, s, grid, 3, measured_);
    const BestFitAgreement h = best_fit_agreement(kData + "/knowledge", *models_, models_file_, s, grid, 3, measured_);
    EXPECT_GE(t.share(), 0.90) << t.subsystem << ": " << t.agree << " of " << t.scenes
                               << (t.examples.empty() ? "" : "; e.g. " + t.examples[0].scene + " selected " +
                                                                 t.examples[0].selected + ", best " +
                                                                 t.examples[0].best);
    EXPECT_EQ(t.no_rule_fired, 0) << t.subsystem;
    tuned_agree += t.agree;
    thesis_agree += h.agree;
    scenes += t.scenes;
    measured += t.measured;
  }
  EXPECT_GE(tuned_agree, 0.95 * scenes) << tuned_agree << " of " << scenes;
  EXPECT_LT(thesis_agree, 0.75 * scenes) << thesis_agree << " of " << scenes;
  // The drawn subsystems' held-out scenes are judged on measured frames.
  EXPECT_GT(measured, scenes / 2);
}

// Held-out scenes share nothing with the tuning grid (resolution and light counts differ).
TEST_F(Tune, TheHeldOutGridIsDisjointFromTheTuningGrid) {
  for (scene::Subsystem s : scene::kAllSubsystems) {
    for (const scene::SceneSpec& a : held_out_grid(s)) {
      for (const scene::SceneSpec& b : best_fit_grid(s)) {
        EXPECT_FALSE(a.width == b.width && a.height == b.height) << scene::subsystem_name(s);
        EXPECT_NE(a.static_lights + a.dynamic_lights, b.static_lights + b.dynamic_lights);
      }
    }
  }
}

// Each threshold is recomputed here from the tuning grid's measured frames and the
// models' predictions: it misjudges what the record says, never more scenes than the
// budget line, and the budget line stays where the models and the measurements agree.
TEST_F(Tune, ThresholdsMisjudgeNoMoreMeasuredScenesThanTheBudgetLine) {
  int levels_with_measurements = 0;
  for (const TunedKnowledgeBase& kb : *tuned_) {
    const scene::Subsystem s = *scene::parse_subsystem(kb.subsystem);
    for (const LevelThreshold& l : kb.levels) {
      const std::string v = scene::has_device(s) ? "cpu." + l.term : l.term;
      int n = 0, fit = 0, wrong_t = 0, wrong_1 = 0;
      for (const scene::SceneSpec& spec : best_fit_grid(s)) {
        if (v == "octree_sse" && spec.dynamic_lights > 0) continue;  // only with static lights
        const std::optional<double> m = measured_->frame_ms(spec, s, v);
        if (!m) continue;
        const model::FramePrediction p = model::predict_frame(*models_, spec, {{s, v}});
        const double budget = 1000.0 / spec.budget_fps;
        const double load = p.frame_ms / budget;
        const bool fits = *m <= budget;
        ++n;
        fit += fits ? 1 : 0;
        wrong_t += (load <= l.threshold) != fits ? 1 : 0;
        wrong_1 += (load <= 1.0) != fits ? 1 : 0;
      }
      EXPECT_EQ(n, l.measured) << kb.subsystem << " " << l.term;
      EXPECT_EQ(fit, l.measured_fit) << kb.subsystem << " " << l.term;
      EXPECT_EQ(wrong_t, l.wrong_at_threshold) << kb.subsystem << " " << l.term;
      EXPECT_EQ(wrong_1, l.wrong_at_budget) << kb.subsystem << " " << l.term;
      EXPECT_LE(l.wrong_at_threshold, l.wrong_at_budget) << kb.subsystem << " " << l.term;
      if (l.measured == 0 || l.wrong_at_budget == 0) {
        EXPECT_EQ(l.threshold, 1.0) << kb.subsystem << " " << l.term;
      }
      EXPECT_GE(l.threshold, 0.5);
      EXPECT_LE(l.threshold, 2.0);
      levels_with_measurements += l.measured > 0 ? 1 : 0;
    }
  }
  EXPECT_GE(levels_with_measurements, 5);
}

// Without measurements every threshold is the budget line and the tuned knowledge base
// selects exactly what the models say fits, on every held-out scene.
TEST(TuneWithoutMeasurements, SelectsTheModelsBestFitEverywhere) {
  SKIP_UNDER_SANITIZERS();
  const std::string file = kData + "/models/84017e46351272e3.json";
  const model::ModelsFile models = model::read_models_file(file);
  TuneOptions o;
  o.thesis_kb_dir = kData + "/knowledge";
  o.models = &models;
  o.models_file = file;
  o.subsystems = {scene::Subsystem::kShading, scene::Subsystem::kShadows, scene::Subsystem::kPhysics};
  const std::vector<TunedKnowledgeBase> tuned = tune(o);
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("frameplan_tune_plain_" + std::to_string(std::random_device{}())))
                              .string();
  write_tuned(tuned, dir);
  for (const TunedKnowledgeBase& kb : tuned) {
    for (const LevelThreshold& l : kb.levels) EXPECT_EQ(l.threshold, 1.0) << kb.subsystem;
    const scene::Subsystem s = *scene::parse_subsystem(kb.subsystem);
    const BestFitAgreement a = best_fit_agreement(dir, models, file, s, held_out_grid(s), 3);
    EXPECT_EQ(a.agree, a.scenes) << kb.subsystem
                                 << (a.examples.empty() ? "" : ": " + a.examples[0].scene + " selected " +
                                                                   a.examples[0].selected + ", best " +
                                                                   a.examples[0].best);
  }
  std::filesystem::remove_all(dir);
}

// The fact database gives each level's load: the models' frame with that level in place,
// over the budget; a level the knowledge base does not select is no fact.
TEST_F(Tune, DecideGivesEachLevelsLoadFromTheModels) {
  scene::SceneSpec spec = best_fit_grid(scene::Subsystem::kShading)[3];
  DecideOptions o;
  o.kb_dir = *dir_;
  o.models = models_;
  o.models_file = models_file_;
  o.explain = true;
  const Decision d = decide(spec, o);
  ASSERT_EQ(d.subsystems.size(), 1u);
  const SubsystemDecision& sd = d.subsystems[0];
  for (const char* level : {"medium", "high", "very_high"}) {
    const FactValue& f = sd.facts.at(std::string("load_at_") + level);
    const model::FramePrediction p = model::predict_frame(*models_, spec, {{scene::Subsystem::kShading, level}});
    EXPECT_NEAR(f.value, p.frame_ms * spec.budget_fps / 1000.0, 1e-9) << level;
    EXPECT_EQ(f.source, "models");
    EXPECT_NE(f.detail.find(level), std::string::npos) << f.detail;
  }
  EXPECT_EQ(sd.variant, best_fit_variant(*models_, nullptr, spec, scene::Subsystem::kShading,
                                         ranked_variants(fuzzy::Selector::load(*dir_, {"shading"}),
                                                         scene::Subsystem::kShading)));
  // A given level's load overrides the models.
  o.given = {{"load_at_very_high", 0.2}};
  EXPECT_EQ(decide(spec, o).subsystems[0].variant, "very_high");
}

// The replay feeds a tuned knowledge base its level loads; the thesis's facts cannot, so
// its rule verification is "not applicable", not a failure; the thesis's folder replayed
// beside it on the same frames keeps its own verification.
TEST_F(Tune, ReplayJudgesTheTunedBesideTheThesissOnTheSameFrames) {
  ReplayOptions r;
  r.mode = Mode::kModel;
  r.kb_dir = *dir_;
  r.compare_kb_dir = kData + "/knowledge";
  r.models = models_;
  const ReplayReport tuned = replay(load_scenarios(kData + "/scenarios"), r);
  EXPECT_EQ(tuned.failed, 0);
  EXPECT_EQ(tuned.not_applicable, tuned.steps);
  r.kb_dir = kData + "/knowledge";
  r.compare_kb_dir = "";
  const ReplayReport thesis = replay(load_scenarios(kData + "/scenarios"), r);
  EXPECT_EQ(thesis.not_applicable, 0);
  EXPECT_EQ(thesis.failed, 0);
  // The compared column is the thesis's own replay.
  EXPECT_EQ(tuned.compare_model_best_fit, thesis.model_best_fit);
  EXPECT_GT(tuned.model_best_fit, thesis.model_best_fit);
  for (const ScenarioResult& s : tuned.scenarios) {
    for (const StepResult& st : s.steps) {
      EXPECT_TRUE(st.compare_model.available);
      EXPECT_EQ(st.compare_model.best_that_fits, st.model.best_that_fits);
    }
  }
}

// The side-by-side table (tune's output and the report's section): a row per subsystem
// with both folders' shares, and the replay line.
TEST_F(Tune, TheComparisonTableHasBothColumns) {
  KbComparison k;
  k.models_file = models_file_;
  k.columns.push_back(judge_knowledge_bases("tuned", *dir_, *models_, models_file_, measured_, {scene::Subsystem::kShading}));
  k.columns.push_back(
      judge_knowledge_bases("thesis", kData + "/knowledge", *models_, models_file_, measured_, {scene::Subsystem::kShading}));
  k.columns[0].replay_model_best_fit = 10;
  k.columns[1].replay_model_best_fit = 5;
  k.replay_steps = 12;
  const std::string md = comparison_markdown(k);
  EXPECT_NE(md.find("| subsystem | tuning grid: tuned | thesis | held-out grid: tuned | thesis |"), std::string::npos) << md;
  EXPECT_NE(md.find("| shading | " + std::to_string(k.columns[0].grid[0].agree) + "/"), std::string::npos) << md;
  EXPECT_NE(md.find("with the models' loads tuned 10, thesis 5."), std::string::npos) << md;
}

// The tuned files carry their evidence: each level's threshold with the measured scenes it
// rests on, and where the level is the best fit on the tuning grid.
TEST_F(Tune, EachThresholdIsCommentedWithItsMeasurements) {
  for (const TunedKnowledgeBase& kb : *tuned_) {
    for (const LevelThreshold& l : kb.levels) {
      const std::string fuzzify = "FUZZIFY load_at_" + l.term;
      const std::size_t at = kb.fcl.find(fuzzify);
      ASSERT_NE(at, std::string::npos) << kb.subsystem << " " << l.term;
      const std::string block = kb.fcl.substr(at, kb.fcl.find("END_FUZZIFY", at) - at);
      if (l.measured > 0) {
        EXPECT_NE(block.find(std::to_string(l.measured) + " tuning scenes measured"), std::string::npos) << block;
      } else {
        EXPECT_NE(block.find("the budget line"), std::string::npos) << block;
      }
      EXPECT_FALSE(l.best_fit_where.empty());
    }
  }
}

}  // namespace
}  // namespace frameplan::validate
