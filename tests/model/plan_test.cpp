// plan_frame where nothing fits (composition.h Remedy): each change it names meets the
// target by the models, and is the largest (or smallest) such change.
#include <gtest/gtest.h>

#include "frameplan/model/composition.h"
#include "frameplan/model/models_file.h"
#include "frameplan/model/work_features.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::model {
namespace {

const std::string kData = std::string(FRAMEPLAN_SOURCE_DIR) + "/data";

// A 1280x720 frame with ten cars, five lights, particles and five subsystems on auto.
scene::SceneSpec heavy() {
  return scene::parse_scene(R"({"resolution": [1280, 720], "mesh": "car", "objects": 10, "particles": 3000,
      "lights": {"static": 0, "dynamic": 5}, "caster_distance": 20, "budget_fps": 30,
      "effects": {"shadows": "auto", "shading": "auto", "reflection": "auto", "post": "auto",
                  "particles": "auto"}})",
                            "heavy.json");
}

std::map<scene::Subsystem, std::string> planned(const Plan& p) {
  std::map<scene::Subsystem, std::string> out;
  for (const SubsystemPlan& s : p.subsystems) out[s.subsystem] = s.variant;
  return out;
}

TEST(PlanRemedies, EachChangeMeetsTheTargetAndIsTheLargestThatDoes) {
  for (const char* machine : {"84017e46351272e3", "6aec72d885c7b916"}) {
    SCOPED_TRACE(machine);
    const ModelsFile models = read_models_file(kData + "/models/" + machine + ".json");
    const scene::SceneSpec spec = heavy();
    const Plan p = plan_frame(models, spec, 30);
    ASSERT_GT(p.frame.frame_ms, p.budget_ms);
    ASSERT_FALSE(p.remedies.empty());
    const auto chosen = planned(p);
    bool resolution = false, speed = false;
    for (const Remedy& r : p.remedies) {
      SCOPED_TRACE(r.kind + ": " + r.change);
      EXPECT_LE(r.frame.frame_ms, p.budget_ms);
      if (r.kind == "resolution") {
        resolution = true;
        int w = 0, h = 0;
        ASSERT_EQ(std::sscanf(r.change.c_str(), "%dx%d", &w, &h), 2);
        scene::SceneSpec s = spec;
        s.width = w;
        s.height = h;
        EXPECT_LE(predict_frame(models, s, chosen).frame_ms, p.budget_ms);
        // Noticeably larger misses: the change is no smaller than it needs to be.
        s.width = w * 21 / 20;
        s.height = h * 21 / 20;
        EXPECT_GT(predict_frame(models, s, chosen).frame_ms, p.budget_ms);
        EXPECT_NEAR(static_cast<double>(w) / h, 1280.0 / 720, 0.02);
      }
      if (r.kind == "gpu speed") {
        speed = true;
        double f = 0;
        ASSERT_EQ(std::sscanf(r.change.c_str(), "%lf", &f), 1);
        EXPECT_GT(f, 1.0);
        Scaling slower;
        slower.gpu_speed = f * 0.95;
        EXPECT_GT(predict_frame(models, spec, chosen, Composition::kSum, slower).frame_ms, p.budget_ms);
      }
    }
    EXPECT_TRUE(resolution);
    EXPECT_TRUE(speed);
  }
}

TEST(PlanRemedies, NoneWhereThePlanMeetsTheTarget) {
  const ModelsFile models = read_models_file(kData + "/models/6aec72d885c7b916.json");
  scene::SceneSpec spec = heavy();
  spec.width = 160;
  spec.height = 90;
  spec.objects = 1;
  spec.dynamic_lights = 1;
  const Plan p = plan_frame(models, spec, 30);
  ASSERT_LE(p.frame.frame_ms, p.budget_ms);
  EXPECT_TRUE(p.remedies.empty());
}

}  // namespace
}  // namespace frameplan::model

namespace frameplan::model {
namespace {

// No part's interval is narrower than its fit was wrong on configurations it had not seen
// (0.84 of its held-out p95, relative to the frame those errors are of), off the measured
// grid too: a grouping at 1366x768 with 5 lights, which no sweep measured.
TEST(PartIntervals, NoNarrowerThanTheFitsHeldOutSpread) {
  for (const char* machine : {"84017e46351272e3", "6aec72d885c7b916"}) {
    SCOPED_TRACE(machine);
    const ModelsFile models = read_models_file(kData + "/models/" + machine + ".json");
    int checked = 0;
    for (const auto& [name, m] : models.variants) {
      if (name.rfind("physics.", 0) == 0 || name.rfind("particles.", 0) == 0 || name == "frame.base") continue;
      const std::size_t dot = name.find('.');
      scene::SceneSpec spec = heavy();
      spec.width = 1366;
      spec.height = 768;
      spec.objects = 1;
      spec.particles = 0;
      spec.effects.clear();
      spec.effects[*scene::parse_subsystem(name.substr(0, dot))] = scene::EffectChoice{false, name.substr(dot + 1)};
      const FramePrediction p = predict_frame(models, spec);
      ASSERT_EQ(p.parts.size(), 2u) << name;
      const PartPrediction& part = p.parts[1];
      const double p95 = std::max(m.cv_lights.predictions > 0 ? m.cv_lights.p95_abs_rel_error : 0.0,
                                  m.cv_meshes.predictions > 0 ? m.cv_meshes.p95_abs_rel_error : 0.0);
      const double relative_to = part.cost.frame_ms + (m.on_base ? p.parts[0].cost.frame_ms : 0.0);
      EXPECT_GE(part.cost.high_ms - part.cost.frame_ms, 0.84 * p95 * relative_to * (1 - 1e-9)) << name;
      EXPECT_GT(part.cost.high_ms - part.cost.frame_ms, 0.0) << name;
      ++checked;
    }
    EXPECT_GE(checked, 15);
  }
}

}  // namespace
}  // namespace frameplan::model

namespace frameplan::model {
namespace {

// A part predicted beyond the rows it was fitted on is less sure: each doubling of a term
// past its fitted range adds the half-width once more; inside the ranges nothing changes.
TEST(PartIntervals, WidenWithTheDistanceBeyondTheFittedRows) {
  const ModelsFile shipped = read_models_file(kData + "/models/6aec72d885c7b916.json");
  scene::SceneSpec spec = heavy();
  spec.effects.clear();
  spec.particles = 0;
  spec.objects = 1;
  const auto base_half = [&](const ModelsFile& m, const scene::SceneSpec& s) {
    const FramePrediction p = predict_frame(m, s);
    return p.parts.at(0).cost.high_ms - p.parts.at(0).cost.frame_ms;
  };
  // Ranges that hold every scene: the interval is the one without ranges.
  ModelsFile wide = shipped;
  FitResult& f = wide.variants.at("frame.base").fit;
  f.term_min.assign(f.terms.size(), 0.0);
  f.term_max.assign(f.terms.size(), 1e30);
  EXPECT_DOUBLE_EQ(base_half(wide, spec), base_half(shipped, spec));
  // Ranges that end at a quarter of this scene's pixels (and at every other term's value
  // here): its pixel terms are two doublings out, the half-width at least three times.
  ModelsFile narrow = wide;
  FitResult& g = narrow.variants.at("frame.base").fit;
  scene::SceneSpec quarter = spec;
  quarter.width /= 2;
  quarter.height /= 2;
  // The observation predict_frame makes of a spec (composition.cpp).
  const auto observed = [](const scene::SceneSpec& s) {
    const scene::Features f = scene::features(s);
    return part_observation(scene_observation(f.static_lights, f.dynamic_lights, f.polygons, f.objects,
                                              f.particles, f.pixels, f.mesh, layout_work(f)),
                            "frame.base", false);
  };
  const Observation at_quarter = observed(quarter);
  const Observation here = observed(spec);
  for (std::size_t k = 0; k < g.terms.size(); ++k) g.term_min[k] = 0;
  for (std::size_t k = 0; k < g.terms.size(); ++k) {
    g.term_max[k] = std::max(g.terms[k].evaluate(at_quarter), 1e-12);
  }
  const double d = extrapolation_doublings(g, here);
  EXPECT_NEAR(d, 2.0, 0.05);
  EXPECT_GE(base_half(narrow, spec), 2.9 * base_half(shipped, spec));
}

}  // namespace
}  // namespace frameplan::model
