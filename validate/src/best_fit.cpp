#include "frameplan/validate/best_fit.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/model/composition.h"
#include "frameplan/validate/decide.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

namespace {

std::string frame_key(const std::string& qualified, const std::string& mesh, int w, int h, int static_lights,
                      int dynamic_lights, int objects, int particles) {
  std::ostringstream k;
  k << qualified << "|" << mesh << "|" << w << "x" << h << "|" << static_lights << "|" << dynamic_lights << "|"
    << objects << "|" << particles;
  return k.str();
}

scene::SceneSpec grid_scene(scene::Subsystem subsystem, int w, int h, const std::string& mesh, int static_lights,
                            int dynamic_lights, double distance, double budget_fps, int quantity) {
  scene::SceneSpec s;
  s.width = w;
  s.height = h;
  s.mesh = mesh;
  s.objects = subsystem == scene::Subsystem::kPhysics ? quantity : 1;
  s.particles = subsystem == scene::Subsystem::kParticles ? quantity : 0;
  s.static_lights = static_lights;
  s.dynamic_lights = dynamic_lights;
  s.caster_distance = distance;
  s.budget_fps = budget_fps;
  s.effects[subsystem] = scene::EffectChoice{true, ""};
  return s;
}

}  // namespace

void MeasuredFrames::add(const Measurements& measurements) {
  for (const MeasuredPoint& p : measurements.points()) {
    if (p.noisy || !(p.frame_ms > 0)) continue;
    const std::string key =
        frame_key(p.variant, p.mesh, p.width, p.height, p.static_lights, p.dynamic_lights, p.objects, p.particles);
    auto& [sum, n] = sums_[key];
    sum += p.frame_ms;
    ++n;
    by_key_[key] = sum / n;
  }
}

std::optional<double> MeasuredFrames::frame_ms(const scene::SceneSpec& spec, scene::Subsystem subsystem,
                                               const std::string& variant) const {
  if (spec.effects.size() != 1 || spec.effects.count(subsystem) == 0) return std::nullopt;
  const auto it = by_key_.find(frame_key(scene::qualified_name(subsystem, variant), spec.mesh, spec.width,
                                         spec.height, spec.static_lights, spec.dynamic_lights, spec.objects,
                                         spec.particles));
  if (it == by_key_.end()) return std::nullopt;
  return it->second;
}

std::vector<scene::SceneSpec> held_out_grid(scene::Subsystem subsystem) {
  std::vector<scene::SceneSpec> out;
  std::vector<int> quantities = {0};
  if (subsystem == scene::Subsystem::kPhysics) quantities = {50, 100, 150};
  if (subsystem == scene::Subsystem::kParticles) quantities = {3000, 6000};
  const std::vector<bool> all_static =
      subsystem == scene::Subsystem::kShadows ? std::vector<bool>{false, true} : std::vector<bool>{false};
  for (const auto& [w, h] : {std::pair{480, 270}, std::pair{960, 540}}) {
    for (const char* mesh : {"car", "tiger"}) {
      for (int lights : {3, 5, 7, 10, 14}) {
        for (double distance : {25.0, 60.0}) {
          for (double fps : {30.0, 60.0}) {
            for (bool st : all_static) {
              for (int q : quantities) {
                out.push_back(grid_scene(subsystem, w, h, mesh, st ? lights : 0, st ? 0 : lights, distance, fps, q));
              }
            }
          }
        }
      }
    }
  }
  return out;
}

std::string best_fit_variant(const model::ModelsFile& models, const MeasuredFrames* measured,
                             const scene::SceneSpec& spec, scene::Subsystem subsystem,
                             const std::vector<std::string>& variants, bool* from_measurement) {
  const double budget = 1000.0 / spec.budget_fps;
  std::string best = variants.front();
  bool any_measured = false;
  for (const std::string& v : variants) {
    // octree_sse precomputes its volumes per static light: no candidate with a dynamic one.
    if (v == "octree_sse" && spec.dynamic_lights > 0) continue;
    const std::optional<double> m = measured != nullptr ? measured->frame_ms(spec, subsystem, v) : std::nullopt;
    double frame = NAN;  // NaN: no frame (a variant without a model)
    if (m) {
      any_measured = true;
      frame = *m;
    } else {
      const model::FramePrediction p = model::predict_frame(models, spec, {{subsystem, v}});
      if (p.unmodelled.empty()) frame = p.frame_ms;
    }
    if (frame <= budget) best = v;
  }
  if (from_measurement != nullptr) *from_measurement = any_measured;
  return best;
}

std::vector<scene::SceneSpec> best_fit_grid(scene::Subsystem subsystem) {
  std::vector<scene::SceneSpec> out;
  std::vector<int> quantities = {0};
  if (subsystem == scene::Subsystem::kPhysics) quantities = {1, 25, 75, 125, 200};
  if (subsystem == scene::Subsystem::kParticles) quantities = {0, 1500, 4500, 7500, 9000};
  for (const auto& [w, h] : {std::pair{320, 180}, std::pair{640, 360}}) {
    for (int lights : {1, 2, 4, 8, 12, 16}) {
      for (double distance : {10.0, 45.0, 80.0}) {
        for (int q : quantities) out.push_back(grid_scene(subsystem, w, h, "car", 0, lights, distance, 60, q));
        // octree_sse is a candidate only where every light is static.
        if (subsystem == scene::Subsystem::kShadows) {
          out.push_back(grid_scene(subsystem, w, h, "car", lights, 0, distance, 60, 0));
        }
      }
    }
  }
  return out;
}

BestFitAgreement best_fit_agreement(const std::string& kb_dir, const model::ModelsFile& models,
                                    const std::string& models_file, scene::Subsystem subsystem,
                                    const std::vector<scene::SceneSpec>& grid, int examples,
                                    const MeasuredFrames* measured) {
  BestFitAgreement out;
  out.subsystem = std::string(scene::subsystem_name(subsystem));
  const fuzzy::Selector selector = fuzzy::Selector::load(kb_dir, {out.subsystem});
  const std::vector<std::string> variants = ranked_variants(selector, subsystem);
  DecideOptions o;
  o.kb_dir = kb_dir;
  o.models = &models;
  o.models_file = models_file;
  for (const scene::SceneSpec& spec : grid) {
    bool from_measurement = false;
    const std::string best = best_fit_variant(models, measured, spec, subsystem, variants, &from_measurement);
    if (from_measurement) ++out.measured;
    const Decision d = decide(spec, o);
    const SubsystemDecision& sd = d.subsystems.front();
    ++out.scenes;
    if (sd.variant.empty()) ++out.no_rule_fired;
    if (!d.settled) ++out.unsettled;
    if (sd.variant == best) {
      ++out.agree;
    } else if (static_cast<int>(out.examples.size()) < examples) {
      std::ostringstream where;
      where << spec.width << "x" << spec.height << " " << spec.mesh;
      if (spec.static_lights > 0) where << " static_lights=" << spec.static_lights;
      if (spec.dynamic_lights > 0 || spec.static_lights == 0) where << " lights=" << spec.dynamic_lights;
      where << " caster_distance=" << spec.caster_distance;
      if (spec.budget_fps != 60) where << " budget_fps=" << spec.budget_fps;
      if (subsystem == scene::Subsystem::kPhysics) where << " objects=" << spec.objects;
      if (subsystem == scene::Subsystem::kParticles) where << " particles=" << spec.particles;
      out.examples.push_back({where.str(), sd.variant, best});
    }
  }
  return out;
}

}  // namespace frameplan::validate
