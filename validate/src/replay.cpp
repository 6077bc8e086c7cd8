#include "frameplan/validate/replay.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/measure/frame_harness.h"
#include "frameplan/measure/sim_harness.h"
#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::validate {
namespace {

// The variant id a knowledge-base term stands for (physics and particles name a device;
// the thesis's rules do not decide it, C10 favours the CPU).
std::string variant_id(scene::Subsystem s, const std::string& level) {
  return scene::has_device(s) ? "cpu." + level : level;
}

class Measurer {
 public:
  explicit Measurer(const ReplayOptions& o) : options_(o) {}
  // Measured frame time of `spec`, or NaN when this build cannot render it.
  double frame_ms(const scene::SceneSpec& spec) {
    const std::string key = scene::to_json_text(spec);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    double ms = std::numeric_limits<double>::quiet_NaN();
    try {
      ms = measure_frame(spec, options_.platform, options_.real_repetition).frame_ms;
    } catch (const std::invalid_argument&) {
      // Not renderable in this build: stays NaN, reported as not measurable.
    }
    cache_[key] = ms;
    return ms;
  }

 private:
  const ReplayOptions& options_;
  std::map<std::string, double> cache_;
};

scene::SceneSpec with_variant(const scene::SceneSpec& spec, scene::Subsystem s,
                              const std::string& variant) {
  scene::SceneSpec out = spec;
  out.effects[s] = scene::EffectChoice{false, variant};
  return out;
}

scene::SceneSpec without(const scene::SceneSpec& spec, scene::Subsystem s) {
  scene::SceneSpec out = spec;
  out.effects.erase(s);
  return out;
}

// Highest-quality alternative whose time (by `pick`) fits the budget.
template <typename Pick>
std::string best_that_fits(const std::vector<Alternative>& alts, scene::Subsystem s, double budget,
                           Pick pick) {
  std::string best;
  int best_rank = -1;
  for (const Alternative& a : alts) {
    const double ms = pick(a);
    if (!std::isfinite(ms) || ms > budget) continue;
    const int rank = *scene::quality_rank(s, variant_id(s, a.variant));
    if (rank > best_rank) {
      best_rank = rank;
      best = a.variant;
    }
  }
  return best;
}

// load_at_<term> of a level with no frame time: beyond every knowledge base's range.
constexpr double kNoFrame = 1e9;

// Whether the facts a knowledge base reads are all in `facts`.
bool has_all(const fuzzy::Selector& selector, const std::string& subsystem,
             const std::map<std::string, double>& facts) {
  for (const std::string& f : selector.facts_needed(subsystem)) {
    if (facts.count(f) == 0) return false;
  }
  return true;
}

// Closed loop over one step: start from `start`, evaluate, let the selection set the next
// load. `time_of(variant)` gives the frame time with that variant in place.
template <typename TimeOf>
Judgement closed_loop(fuzzy::Selector& selector, const std::string& subsystem,
                      const std::map<std::string, double>& scene_facts,
                      const std::vector<Alternative>& alts, const std::string& start, double cpu_ms,
                      double budget, const ReplayOptions& o, TimeOf time_of) {
  Judgement j;
  j.available = true;
  double top_ms = std::numeric_limits<double>::quiet_NaN();
  for (const Alternative& a : alts) {
    const double t = time_of(a.variant);
    if (std::isfinite(t)) top_ms = t;  // alternatives are lowest first: the last finite one
  }
  fuzzy::Hysteresis hysteresis(o.hysteresis);
  std::string current = start;
  std::vector<std::string> history;
  // Asymmetric hysteresis against load-driven limit cycles (a level too costly for the
  // budget is left, the lighter level frees the load, the rules go back up, and so on):
  // a step back UP to a level left within `cooldown` evaluations is held off while the
  // current level meets the budget. Steps down are never held: the frame rate comes first.
  const int cooldown = 2 * o.hysteresis.consecutive + 2;
  std::map<std::string, int> left_at;
  auto rank = [&](const std::string& v) {
    for (std::size_t i = 0; i < alts.size(); ++i) {
      if (alts[i].variant == v) return static_cast<int>(i);  // lowest quality first
    }
    return -1;
  };
  for (int e = 0; e < o.evaluations_per_step; ++e) {
    double now = time_of(current);
    if (!std::isfinite(now)) now = time_of("");
    j.fps_trace.push_back(std::isfinite(now) && now > 0 ? 1000.0 / now
                                                        : std::numeric_limits<double>::quiet_NaN());
    std::map<std::string, double> facts = scene_facts;
    for (const auto& [k, v] :
         load_facts(now, cpu_ms, std::isfinite(top_ms) ? top_ms : now, budget)) {
      facts[k] = v;
    }
    // Each level's own load (what a re-tuned knowledge base reads); a level without a
    // frame time cannot be run, so it reads as far over the budget.
    for (const Alternative& a : alts) {
      const double t = time_of(a.variant);
      facts["load_at_" + a.variant] = std::isfinite(t) ? t / budget : kNoFrame;
    }
    const fuzzy::SubsystemSelection sel = selector.select(subsystem, facts);
    j.facts = facts;
    const int held = hysteresis.update(sel.memberships.data(), sel.memberships.size());
    std::string chosen =
        held >= 0 && !sel.no_rule_fired ? sel.terms[static_cast<std::size_t>(held)] : "";
    if (!chosen.empty() && chosen != current && rank(chosen) > rank(current)) {
      const auto left = left_at.find(chosen);
      const double current_ms = time_of(current);
      if (left != left_at.end() && e - left->second <= cooldown && std::isfinite(current_ms) &&
          current_ms <= budget) {
        chosen = current;
        ++j.held_back;
      }
    }
    if (!chosen.empty() && chosen != current) left_at[current] = e;
    if (!history.empty() && chosen != history.back()) {
      ++j.switches;
      if (history.size() >= 2 && chosen == history[history.size() - 2]) ++j.oscillations;
    }
    history.push_back(chosen);
    j.selection = chosen;
    if (!chosen.empty()) current = chosen;
  }
  return j;
}

}  // namespace

bool selects_best_fit(const Judgement& j, const std::vector<Alternative>& alternatives) {
  if (!j.available || j.selection.empty()) return false;
  if (!j.best_that_fits.empty()) return j.selection == j.best_that_fits;
  return !alternatives.empty() && j.selection == alternatives.front().variant;
}

MeasuredFrame measure_frame(const scene::SceneSpec& spec, render::PlatformKind platform,
                            const measure::RepetitionPolicy& repetition) {
  // Physics and particles are stepped, not drawn: the frame is the drawn frame plus one
  // step of each (a serial sum: on llvmpipe the "GPU" shares the cores with the CPU work;
  // the models file pins the same composition, docs/design.md decision 6).
  MeasuredFrame out;
  scene::SceneSpec drawn = spec;
  for (const scene::Subsystem s : {scene::Subsystem::kPhysics, scene::Subsystem::kParticles}) {
    const auto it = spec.effects.find(s);
    if (it == spec.effects.end() || it->second.automatic) continue;
    const double step = measure::measure_simulation(spec, scene::qualified_name(s, it->second.variant), repetition,
                                                    platform)
                            .step_ms.median;
    out.simulated_ms += step;
    if (it->second.variant.rfind("cpu.", 0) == 0) out.cpu_side_ms += step;
    drawn.effects.erase(s);
  }
  measure::HarnessOptions h;
  h.platform = platform;
  h.repetition = repetition;
  const measure::ConfigMeasurement m = measure::measure_configuration(drawn, h);
  out.drawn_ms = m.frame_ms.median;
  out.frames = static_cast<int>(m.frames.size());
  out.frame_ms = out.drawn_ms + out.simulated_ms;
  return out;
}

std::map<std::string, double> load_facts(double frame_ms, double cpu_ms, double top_ms,
                                         double budget_ms) {
  const double gpu_load = frame_ms / budget_ms;
  const double cpu_load = cpu_ms / budget_ms;
  return {
      {"gpu_load", gpu_load},
      {"cpu_load", cpu_load},
      {"cpu_can_help", cpu_load < 0.8 ? 1.0 : 0.0},
      {"others_need_resources", gpu_load > 1 ? 1.0 : 0.0},
      {"higher_overburdens", top_ms > budget_ms ? 1.0 : 0.0},
      {"smoothness_drop", top_ms > 1000.0 / 30.0 ? 1.0 : 0.0},
  };
}

ReplayReport replay(const std::vector<Scenario>& scenarios, const ReplayOptions& options) {
  const bool want_model = options.mode != Mode::kReal;
  const bool want_real = options.mode != Mode::kModel;
  if (want_model && options.models == nullptr) {
    throw std::invalid_argument("model mode needs a models file");
  }
  ReplayReport report;
  Measurer measurer(options);
  for (const Scenario& sc : scenarios) {
    const scene::Subsystem s = *scene::parse_subsystem(sc.subsystem);
    fuzzy::Selector selector = fuzzy::Selector::load(options.kb_dir, {sc.subsystem});
    std::optional<fuzzy::Selector> compared;
    if (!options.compare_kb_dir.empty()) {
      compared = fuzzy::Selector::load(options.compare_kb_dir, {sc.subsystem});
      std::vector<std::string> mine = selector.variants(sc.subsystem), theirs = compared->variants(sc.subsystem);
      std::sort(mine.begin(), mine.end());
      std::sort(theirs.begin(), theirs.end());
      if (mine != theirs) {
        throw std::invalid_argument(fuzzy::knowledge_base_path(options.compare_kb_dir, sc.subsystem) +
                                    ": selects other variants than " +
                                    fuzzy::knowledge_base_path(options.kb_dir, sc.subsystem) +
                                    "; the two can be compared only on the same alternatives");
      }
    }
    fuzzy::Selector* compare = compared ? &*compared : nullptr;
    ScenarioResult result{sc.id, sc.subsystem, sc.file, {}};
    for (int pass = 0; pass < 2; ++pass) {
      const bool reverse = pass == 1;
      std::string model_current, real_current, compare_model_current, compare_real_current;
      for (std::size_t n = 0; n < sc.steps.size(); ++n) {
        const ScenarioStep& step = sc.steps[reverse ? sc.steps.size() - 1 - n : n];
        StepResult r;
        r.claim = step.claim;
        r.condition = step.condition;
        r.expected = step.expected;
        r.note = step.note;
        r.reverse = reverse;
        r.budget_ms = 1000.0 / step.spec.budget_fps;
        scene::SceneSpec spec = step.spec;
        if (options.width > 0) {
          spec.width = options.width;
          spec.height = options.height;
        }
        const std::map<std::string, double> scene_facts = scene::features(spec).facts();
        // The compared knowledge base's closed loop on the same frames, carrying its own
        // selection from step to step in `current`.
        const auto judge_compared = [&](const StepResult& step_result, std::string& current,
                                        const std::string& best, auto time_of) {
          const std::string from = current.empty() ? step_result.alternatives.front().variant : current;
          Judgement j = closed_loop(*compare, sc.subsystem, scene_facts, step_result.alternatives, from, 0.0,
                                    step_result.budget_ms, options, time_of);
          j.best_that_fits = best;
          if (!j.selection.empty()) current = j.selection;
          return j;
        };

        // Thesis facts: the rule verification.
        std::map<std::string, double> facts = scene_facts;
        for (const auto& [k, v] : step.thesis_facts) facts[k] = v;
        ++report.steps;
        r.thesis_applicable = has_all(selector, sc.subsystem, facts);
        if (r.thesis_applicable) {
          const fuzzy::SubsystemSelection thesis = selector.select(sc.subsystem, facts);
          r.thesis_selection = thesis.variant;
          r.thesis_match = thesis.variant == step.expected;
          (r.thesis_match ? report.verified : report.failed) += 1;
        } else {
          ++report.not_applicable;
        }

        // Alternatives: the knowledge base's terms, lowest quality first.
        for (const std::string& term : selector.variants(sc.subsystem)) r.alternatives.push_back({term});
        std::stable_sort(r.alternatives.begin(), r.alternatives.end(),
                         [&](const Alternative& a, const Alternative& b) {
                           return *scene::quality_rank(s, variant_id(s, a.variant)) <
                                  *scene::quality_rank(s, variant_id(s, b.variant));
                         });
        if (want_model) {
          auto predicted = [&](const std::string& v) {
            std::map<scene::Subsystem, std::string> chosen;
            scene::SceneSpec base = without(spec, s);
            if (v.empty()) return model::predict_frame(*options.models, base).frame_ms;
            chosen[s] = variant_id(s, v);
            const model::FramePrediction p = model::predict_frame(
                *options.models, with_variant(spec, s, variant_id(s, v)), chosen);
            // A variant without a model has no prediction (n/a), not the base frame's.
            return p.unmodelled.empty() ? p.frame_ms : std::numeric_limits<double>::quiet_NaN();
          };
          for (Alternative& a : r.alternatives) a.predicted_ms = predicted(a.variant);
          const std::string start =
              model_current.empty() ? r.alternatives.front().variant : model_current;
          r.model = closed_loop(selector, sc.subsystem, scene_facts, r.alternatives, start, 0.0,
                                r.budget_ms, options, predicted);
          r.model.best_that_fits = best_that_fits(
              r.alternatives, s, r.budget_ms, [](const Alternative& a) { return a.predicted_ms; });
          report.model_best_fit += selects_best_fit(r.model, r.alternatives) ? 1 : 0;
          if (compare) {
            r.compare_model = judge_compared(r, compare_model_current, r.model.best_that_fits, predicted);
            report.compare_model_best_fit += selects_best_fit(r.compare_model, r.alternatives) ? 1 : 0;
          }
          if (!r.model.selection.empty()) model_current = r.model.selection;
          report.model_agrees += r.model.selection == step.expected ? 1 : 0;
          report.oscillations += r.model.oscillations;
        }
        if (want_real) {
          auto measured = [&](const std::string& v) {
            if (v.empty()) return measurer.frame_ms(without(spec, s));
            return measurer.frame_ms(with_variant(spec, s, variant_id(s, v)));
          };
          for (Alternative& a : r.alternatives) a.measured_ms = measured(a.variant);
          const std::string start =
              real_current.empty() ? r.alternatives.front().variant : real_current;
          r.real = closed_loop(selector, sc.subsystem, scene_facts, r.alternatives, start, 0.0,
                               r.budget_ms, options, measured);
          r.real.best_that_fits = best_that_fits(
              r.alternatives, s, r.budget_ms, [](const Alternative& a) { return a.measured_ms; });
          report.real_best_fit += selects_best_fit(r.real, r.alternatives) ? 1 : 0;
          if (compare) {
            r.compare_real = judge_compared(r, compare_real_current, r.real.best_that_fits, measured);
            report.compare_real_best_fit += selects_best_fit(r.compare_real, r.alternatives) ? 1 : 0;
          }
          if (!r.real.selection.empty()) real_current = r.real.selection;
          report.real_agrees += r.real.selection == step.expected ? 1 : 0;
          report.oscillations += r.real.oscillations;
        }
        result.steps.push_back(std::move(r));
      }
    }
    report.scenarios.push_back(std::move(result));
  }
  return report;
}

}  // namespace frameplan::validate
