#include "frameplan/fuzzy/selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace frameplan::fuzzy {
namespace {

const std::string kKnowledge = std::string(FRAMEPLAN_SOURCE_DIR) + "/data/knowledge";

TEST(Selector, LoadsEverySubsystemOfTheThesis) {
  const std::vector<std::string> all = {"shadows",  "shading",   "illumination", "reflection",
                                        "physics", "particles", "post"};
  const Selector s = Selector::load(kKnowledge, all);
  EXPECT_EQ(s.subsystems(), all);
  const auto facts = s.facts_needed("shadows");
  EXPECT_NE(std::find(facts.begin(), facts.end(), "dynamic_lights"), facts.end());
  EXPECT_NE(std::find(facts.begin(), facts.end(), "caster_distance"), facts.end());
}

TEST(Selector, PicksTheVariantWithRunnerUp) {
  Selector s = Selector::load(kKnowledge, {"shadows"});
  // T4.2: >2 and <14 dynamic lights, casters far -> shadow mapping.
  const auto sel =
      s.select("shadows", {{"light_nature", 1}, {"dynamic_lights", 10}, {"caster_distance", 80}});
  EXPECT_EQ(sel.variant, "shadow_map");
  EXPECT_FALSE(sel.runner_up.empty());
  EXPECT_GT(sel.margin, 0.5);
  EXPECT_FALSE(sel.no_rule_fired);
  ASSERT_EQ(sel.terms.size(), sel.memberships.size());
  const auto it = std::find(sel.terms.begin(), sel.terms.end(), "shadow_map");
  ASSERT_NE(it, sel.terms.end());
  EXPECT_NEAR(sel.memberships[static_cast<std::size_t>(it - sel.terms.begin())], 1.0, 1e-12);
}

TEST(Selector, MissingFactsAreNamedWithTheFile) {
  Selector s = Selector::load(kKnowledge, {"shadows"});
  try {
    s.select("shadows", {{"light_nature", 1}});
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("shadows.fcl"), std::string::npos) << what;
    EXPECT_NE(what.find("dynamic_lights"), std::string::npos) << what;
    EXPECT_NE(what.find("caster_distance"), std::string::npos) << what;
  }
}

TEST(Selector, NanFactIsAnError) {
  Selector s = Selector::load(kKnowledge, {"shadows"});
  EXPECT_THROW(s.select("shadows", {{"light_nature", 1},
                                    {"dynamic_lights", NAN},
                                    {"caster_distance", 10}}),
               InputError);
}

TEST(Selector, OutOfRangeFactIsClampedAndReported) {
  Selector s = Selector::load(kKnowledge, {"shadows"});
  const auto sel =
      s.select("shadows", {{"light_nature", 1}, {"dynamic_lights", 64}, {"caster_distance", 10}});
  EXPECT_EQ(sel.variant, "chan_durand");  // T4.2: >= 14 dynamic lights
  ASSERT_EQ(sel.clamped_facts.size(), 1u);
  EXPECT_EQ(sel.clamped_facts[0], "dynamic_lights");
}

TEST(Selector, GapIsReportedAsNoRuleFired) {
  // Shading with the GPU half used, 8 lights and nothing overburdening: rule 3 needs Very
  // High to overburden, rule 4 fewer than 8 lights; neither fires (the thesis's gap).
  Selector s = Selector::load(kKnowledge, {"shading"});
  const auto sel = s.select("shading", {{"gpu_load", 0.5},
                                        {"lights", 8},
                                        {"caster_distance", 10},
                                        {"others_need_resources", 0},
                                        {"higher_overburdens", 0}},
                            /*explain=*/true);
  EXPECT_TRUE(sel.variant.empty());
  EXPECT_TRUE(sel.no_rule_fired);
  EXPECT_TRUE(std::isnan(sel.crisp));
  ASSERT_FALSE(sel.explanation.outputs.empty());
}

TEST(Selector, FileWithoutTheSubsystemOutputIsRejected) {
  const auto dir = std::filesystem::temp_directory_path() / "frameplan_selector_test";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(kKnowledge + "/post.fcl", dir / "shadows.fcl",
                             std::filesystem::copy_options::overwrite_existing);
  try {
    Selector::load(dir.string(), {"shadows"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("named \"shadows\""), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
  EXPECT_THROW(Selector::load(kKnowledge, {"fog"}), InputError);
}

}  // namespace
}  // namespace frameplan::fuzzy
