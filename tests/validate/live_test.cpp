// The live engine (validate/live.h): the selector in the render loop, on real frames.
#include "frameplan/validate/live.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/scene/scene_json.h"
#include "../skip_under_sanitizers.h"

namespace frameplan::validate {
namespace {

const std::string kData = FRAMEPLAN_SOURCE_DIR "/data";

scene::SceneSpec spec_of(const std::string& effects, int lights = 4) {
  return scene::parse_scene(R"({"resolution": [320, 180], "mesh": "car", "objects": 1, "caster_distance": 20,
      "lights": {"static": 0, "dynamic": )" + std::to_string(lights) + R"(}, "budget_fps": 30, "effects": )" + effects + "}",
                            "live.json");
}

LiveOptions options(const std::string& kb, const model::ModelsFile* models) {
  LiveOptions o;
  o.kb_dir = kb;
  o.models = models;
  o.models_file = "models.json";
  o.frames = 40;
  o.evaluate_every = 10;
  return o;
}

TEST(Live, SelectsFromTheFramesItDrawsAndSwitchesInTheRunningRenderer) {
  SKIP_UNDER_SANITIZERS();
  const model::ModelsFile models = model::read_models_file(kData + "/models/6aec72d885c7b916.json");
  const LiveRun r = run_live(spec_of(R"({"shadows": "auto", "shading": "auto"})"),
                             options(kData + "/tuned/6aec72d885c7b916", &models));
  ASSERT_EQ(r.frames.size(), 40u);
  EXPECT_EQ(r.evaluations, 3);  // after frames 10, 20 and 30 (not after the last)
  EXPECT_EQ(r.final_selection.size(), 2u);
  int over = 0;
  for (const LiveFrame& f : r.frames) {
    EXPECT_EQ(f.selection.size(), 2u);
    EXPECT_GT(f.frame_ms, 0);
    if (f.frame_ms > r.budget_ms) ++over;
    if (f.evaluated) {
      // The tuned rules read each level's load; the drawn one is measured.
      EXPECT_EQ(f.facts.count("shading.load_at_medium"), 1u);
    }
  }
  EXPECT_EQ(over, r.over_budget);
  // How often it oscillates depends on the frames this host draws (the closing note gives
  // the counts measured); an oscillation is a switch.
  EXPECT_LE(r.oscillations, static_cast<int>(r.switches.size()));
  // Every switch names its stall, and the first frame after it carries it.
  for (const LiveSwitch& w : r.switches) {
    EXPECT_GT(w.stall_ms, 0) << w.subsystem;
    ASSERT_LT(static_cast<std::size_t>(w.frame), r.frames.size());
    EXPECT_EQ(r.frames[static_cast<std::size_t>(w.frame)].stall_ms, w.stall_ms);
    EXPECT_EQ(r.frames[static_cast<std::size_t>(w.frame)].selection.at(w.subsystem), w.to);
  }
  // Its facts say where they came from.
  for (const SubsystemDecision& sd : r.last_decision.subsystems) {
    for (const auto& [name, f] : sd.facts) {
      if (name.rfind("load_at_", 0) == 0) {
        EXPECT_EQ(f.source, "live") << name;
      }
    }
  }
}

// The thesis's rules alternate where a level over the budget is left and the lighter frame
// brings it back: the engine does not go back to a level it measured over the budget, nor
// leave a frame within the budget for one it expects over it.
TEST(Live, HoldsOffSwitchesTheFramesSayMissTheBudget) {
  SKIP_UNDER_SANITIZERS();
  const model::ModelsFile models = model::read_models_file(kData + "/models/6aec72d885c7b916.json");
  LiveOptions o = options(kData + "/knowledge", &models);
  o.frames = 60;
  const LiveRun r = run_live(spec_of(R"({"shading": "auto"})"), o);
  // Each switch leaves a variant; the window before it is that variant's measured frame.
  const auto window_median = [&](const LiveSwitch& a) {
    std::vector<double> v;
    for (const LiveFrame& f : r.frames) {
      // As the engine reads its window: the frames since the last evaluation, less any stall.
      if (f.frame >= a.frame - o.evaluate_every && f.frame < a.frame) v.push_back(f.frame_ms - f.stall_ms);
    }
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0.0;
    return v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  for (std::size_t i = 0; i < r.switches.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const LiveSwitch& a = r.switches[j];
      const LiveSwitch& b = r.switches[i];
      if (a.subsystem != b.subsystem || b.to != a.from || (b.frame - a.frame) / o.evaluate_every > 3) continue;
      EXPECT_LE(window_median(a), r.budget_ms) << "returned to " << a.from << " at frame " << b.frame;
    }
  }
  // How many returns there are depends on the frames this host draws: a return to a level
  // within the budget is allowed, and counted (LiveRun::oscillations).
  EXPECT_LE(r.oscillations, static_cast<int>(r.switches.size()));

  // A frame within the budget is not left for one expected over it: measured, if drawn
  // before; else the upper end of its prediction interval, scaled as the engine scales.
  std::map<std::string, double> measured;  // variant -> its last window's median
  std::size_t next_switch = 0;
  for (const LiveFrame& f : r.frames) {
    if (!f.evaluated) continue;
    LiveSwitch probe;
    probe.frame = f.frame + 1;
    const double m = window_median(probe);
    const std::string from = f.selection.at("shading");
    measured[from] = m;
    if (next_switch < r.switches.size() && r.switches[next_switch].frame == f.frame + 1) {
      const LiveSwitch& w = r.switches[next_switch++];
      if (m > r.budget_ms) continue;
      const scene::SceneSpec spec = spec_of(R"({"shading": "auto"})");
      double expected = 0;
      if (measured.count(w.to) != 0) {
        expected = measured.at(w.to);
      } else {
        const double drawn = model::predict_frame(models, spec, {{scene::Subsystem::kShading, from}}).frame_ms;
        expected = model::predict_frame(models, spec, {{scene::Subsystem::kShading, w.to}}).high_ms * m / drawn;
      }
      EXPECT_LE(expected, r.budget_ms) << "left " << from << " (" << m << " ms) for " << w.to;
    }
  }
  EXPECT_EQ(next_switch, r.switches.size());
}

TEST(Live, NothingToSelectIsAnError) {
  EXPECT_THROW(run_live(spec_of(R"({"shading": "low"})"), options(kData + "/knowledge", nullptr)),
               std::invalid_argument);
  LiveOptions bad = options(kData + "/knowledge", nullptr);
  bad.evaluate_every = 0;
  EXPECT_THROW(run_live(spec_of(R"({"shading": "auto"})"), bad), std::invalid_argument);
}

// Without models the selections not drawn have no loads: a rule base that reads them says
// which fact is missing rather than guessing.
TEST(Live, WithoutModelsAWhatIfIsAMissingFact) {
  try {
    run_live(spec_of(R"({"shading": "auto"})"), options(kData + "/tuned/6aec72d885c7b916", nullptr));
    FAIL() << "expected MissingFacts";
  } catch (const MissingFacts& e) {
    EXPECT_NE(std::string(e.what()).find("load_at_"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace frameplan::validate
