#include "frameplan/validate/best_fit.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/model/composition.h"
#include "frameplan/validate/decide.h"

namespace frameplan::validate {

std::vector<scene::SceneSpec> best_fit_grid(scene::Subsystem subsystem) {
  std::vector<scene::SceneSpec> out;
  std::vector<int> quantities = {0};
  if (subsystem == scene::Subsystem::kPhysics) quantities = {1, 25, 75, 125, 200};
  if (subsystem == scene::Subsystem::kParticles) quantities = {0, 1500, 4500, 7500, 9000};
  for (const auto& [w, h] : {std::pair{320, 180}, std::pair{640, 360}}) {
    for (int lights : {1, 2, 4, 8, 12, 16}) {
      for (double distance : {10.0, 45.0, 80.0}) {
        for (int q : quantities) {
          scene::SceneSpec s;
          s.width = w;
          s.height = h;
          s.mesh = "car";
          s.objects = subsystem == scene::Subsystem::kPhysics ? q : 1;
          s.particles = subsystem == scene::Subsystem::kParticles ? q : 0;
          s.static_lights = 0;
          s.dynamic_lights = lights;
          s.caster_distance = distance;
          s.budget_fps = 60;
          s.effects[subsystem] = scene::EffectChoice{true, ""};
          out.push_back(s);
        }
      }
    }
  }
  return out;
}

BestFitAgreement best_fit_agreement(const std::string& kb_dir, const model::ModelsFile& models,
                                    const std::string& models_file, scene::Subsystem subsystem,
                                    const std::vector<scene::SceneSpec>& grid, int examples) {
  BestFitAgreement out;
  out.subsystem = std::string(scene::subsystem_name(subsystem));
  const fuzzy::Selector selector = fuzzy::Selector::load(kb_dir, {out.subsystem});
  const std::vector<std::string> variants = ranked_variants(selector, subsystem);
  DecideOptions o;
  o.kb_dir = kb_dir;
  o.models = &models;
  o.models_file = models_file;
  for (const scene::SceneSpec& spec : grid) {
    const double budget = 1000.0 / spec.budget_fps;
    std::string best = variants.front();
    for (const std::string& v : variants) {
      // octree_sse precomputes its volumes per static light: no candidate with a dynamic one.
      if (v == "octree_sse" && spec.dynamic_lights > 0) continue;
      const model::FramePrediction p = model::predict_frame(models, spec, {{subsystem, v}});
      if (p.unmodelled.empty() && p.frame_ms <= budget) best = v;
    }
    const Decision d = decide(spec, o);
    const SubsystemDecision& sd = d.subsystems.front();
    ++out.scenes;
    if (sd.variant.empty()) ++out.no_rule_fired;
    if (!d.settled) ++out.unsettled;
    if (sd.variant == best) {
      ++out.agree;
    } else if (static_cast<int>(out.examples.size()) < examples) {
      std::ostringstream where;
      where << spec.width << "x" << spec.height << " lights=" << spec.dynamic_lights
            << " caster_distance=" << spec.caster_distance;
      if (subsystem == scene::Subsystem::kPhysics) where << " objects=" << spec.objects;
      if (subsystem == scene::Subsystem::kParticles) where << " particles=" << spec.particles;
      out.examples.push_back({where.str(), sd.variant, best});
    }
  }
  return out;
}

}  // namespace frameplan::validate
