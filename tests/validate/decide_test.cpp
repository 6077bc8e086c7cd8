// The selector's fact database and its loop over the models (validate/decide.h), on the
// shipped knowledge bases and models files.
#include "frameplan/validate/decide.h"

#include <gtest/gtest.h>

#include "frameplan/model/composition.h"
#include "frameplan/validate/best_fit.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::validate {
namespace {

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";

DecideOptions with_models(const model::ModelsFile& models, const std::string& file) {
  DecideOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models = &models;
  o.models_file = file;
  return o;
}

scene::SceneSpec small_auto() {
  return scene::parse_scene(R"({"resolution": [320, 180], "mesh": "car", "objects": 1,
      "lights": {"static": 0, "dynamic": 2}, "caster_distance": 20, "budget_fps": 60,
      "effects": {"shadows": "auto", "shading": "auto", "post": "auto", "reflection": "auto",
                  "illumination": "auto"}})",
                            "small_auto.json");
}

// The loads are the frame's with the selection in place: each load fact equals what the
// models predict for the kept selection, and the loop either settled (a fixed point: the
// rules pick the kept selection at its own loads) or says it did not and keeps a
// selection whose frame meets the budget where one of the alternatives does.
TEST(Decide, LoadFactsAreThoseOfTheFrameWithTheSelectionInPlace) {
  for (const char* machine : {"84017e46351272e3", "6aec72d885c7b916"}) {
    const std::string file = kData + "/models/" + machine + ".json";
    const model::ModelsFile models = model::read_models_file(file);
    const scene::SceneSpec spec = small_auto();
    const Decision d = decide(spec, with_models(models, file));
    ASSERT_EQ(d.subsystems.size(), 5u) << machine;
    std::map<scene::Subsystem, std::string> state;
    for (const SubsystemDecision& s : d.subsystems) {
      ASSERT_FALSE(s.variant.empty()) << machine << " " << s.subsystem;
      state[*scene::parse_subsystem(s.subsystem)] = s.variant;
    }
    const double frame = model::predict_frame(models, spec, state).frame_ms;
    ASSERT_TRUE(d.predicted_frame_ms.has_value());
    EXPECT_NEAR(*d.predicted_frame_ms, frame, 1e-9 * frame) << machine;
    for (const SubsystemDecision& s : d.subsystems) {
      const auto it = s.facts.find("gpu_load");
      if (it == s.facts.end()) continue;
      EXPECT_EQ(it->second.source, "models");
      EXPECT_NEAR(it->second.value, frame / (1000.0 / 60), 1e-9) << machine << " " << s.subsystem;
      EXPECT_EQ(s.facts.at("others_need_resources").value, frame > 1000.0 / 60 ? 1.0 : 0.0);
      if (d.settled) {
        EXPECT_TRUE(s.rules_pick.empty()) << s.subsystem;
      }
    }
    if (!d.settled) {
      EXPECT_NE(d.note.find("alternate"), std::string::npos) << d.note;
      EXPECT_LE(frame, 1000.0 / 60) << machine << ": " << d.note;
    }
    EXPECT_LE(d.evaluations, 12);
  }
}

// The top variant's frame decides higher_overburdens and smoothness_drop.
TEST(Decide, HigherOverburdensReadsTheFrameWithTheTopVariant) {
  const std::string file = kData + "/models/84017e46351272e3.json";
  const model::ModelsFile models = model::read_models_file(file);
  const scene::SceneSpec spec = small_auto();
  const Decision d = decide(spec, with_models(models, file));
  std::map<scene::Subsystem, std::string> state;
  for (const SubsystemDecision& s : d.subsystems) state[*scene::parse_subsystem(s.subsystem)] = s.variant;
  for (const SubsystemDecision& s : d.subsystems) {
    const auto it = s.facts.find("higher_overburdens");
    if (it == s.facts.end()) continue;
    std::map<scene::Subsystem, std::string> top = state;
    const scene::Subsystem sub = *scene::parse_subsystem(s.subsystem);
    top[sub] = s.subsystem == "shading" ? "very_high" : "high";  // the knowledge bases' top terms
    const double ms = model::predict_frame(models, spec, top).frame_ms;
    EXPECT_EQ(it->second.value, ms > 1000.0 / 60 ? 1.0 : 0.0) << s.subsystem << " " << it->second.detail;
  }
}

// Given facts win; with every load fact given the decision needs no models and one round.
TEST(Decide, GivenFactsOverrideAndNeedNoModels) {
  DecideOptions o;
  o.kb_dir = kData + "/knowledge";
  o.models_problem = "none given";
  o.given = {{"gpu_load", 0.5}, {"others_need_resources", 0}, {"higher_overburdens", 0},
             {"lights", 30}};
  scene::SceneSpec no_reflection = small_auto();
  no_reflection.effects.erase(scene::Subsystem::kReflection);
  const Decision d = decide(no_reflection, o);
  ASSERT_EQ(d.subsystems.size(), 4u);
  EXPECT_EQ(d.evaluations, 1);
  EXPECT_TRUE(d.settled);
  for (const SubsystemDecision& s : d.subsystems) {
    if (s.facts.count("lights")) {
      EXPECT_EQ(s.facts.at("lights").value, 30);
      EXPECT_EQ(s.facts.at("lights").source, "given");
    }
  }
  // Reflection also reads the CPU: nothing gives it, and the error says so.
  scene::SceneSpec with_reflection = small_auto();
  o.given.erase("lights");
  try {
    decide(with_reflection, o);
    FAIL() << "reflection decided without cpu_load";
  } catch (const MissingFacts& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cpu_load, needed by reflection (no models: none given)"), std::string::npos) << what;
  }
}

// A variant the models file has no model for: its load facts cannot be predicted, and the
// error names the variant and the file.
TEST(Decide, AVariantWithoutAModelIsNamed) {
  const std::string file = kData + "/models/84017e46351272e3.json";
  model::ModelsFile models = model::read_models_file(file);
  models.variants.erase("shading.very_high");
  try {
    decide(small_auto(), with_models(models, file));
    FAIL() << "decided without a model for shading.very_high";
  } catch (const MissingFacts& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("higher_overburdens, needed by shading (" + file + " has no model for shading.very_high)"),
              std::string::npos)
        << what;
  }
}

// The best-fit share counts what it says: on each scene, the decision against the best
// quality that meets the budget, worked out here from the models.
TEST(BestFit, AgreementCountsTheScenesWhereTheDecisionIsTheBestThatFits) {
  const std::string file = kData + "/models/84017e46351272e3.json";
  const model::ModelsFile models = model::read_models_file(file);
  std::vector<scene::SceneSpec> grid = best_fit_grid(scene::Subsystem::kShading);
  ASSERT_EQ(grid.size(), 36u);
  grid.resize(6);
  const BestFitAgreement b =
      best_fit_agreement(kData + "/knowledge", models, file, scene::Subsystem::kShading, grid, 10);
  EXPECT_EQ(b.scenes, 6);
  int agree = 0;
  for (const scene::SceneSpec& spec : grid) {
    std::string best = "low";
    for (const char* v : {"low", "medium", "high", "very_high"}) {
      if (model::predict_frame(models, spec, {{scene::Subsystem::kShading, v}}).frame_ms <= 1000.0 / 60) best = v;
    }
    DecideOptions o = with_models(models, file);
    agree += decide(spec, o).subsystems.front().variant == best ? 1 : 0;
  }
  EXPECT_EQ(b.agree, agree);
  EXPECT_EQ(static_cast<int>(b.examples.size()), 6 - agree);
  EXPECT_EQ(best_fit_grid(scene::Subsystem::kPhysics).size(), 180u);
}

}  // namespace
}  // namespace frameplan::validate
