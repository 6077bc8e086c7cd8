#include "frameplan/validate/live.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "frameplan/model/composition.h"
#include "frameplan/model/cross_validation.h"
#include "frameplan/render/mesh.h"
#include "frameplan/render/renderer.h"
#include "frameplan/render/run.h"
#include "frameplan/render/scene_simulation.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"

namespace frameplan::validate {
namespace {

using Clock = std::chrono::steady_clock;
using State = std::map<scene::Subsystem, std::string>;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) { return v.empty() ? 0.0 : model::quantile(std::move(v), 0.5); }

scene::SceneSpec with_state(const scene::SceneSpec& spec, const State& state) {
  scene::SceneSpec s = spec;
  for (const auto& [sub, v] : state) s.effects[sub] = scene::EffectChoice{false, v};
  return s;
}

// The renderer, its shadow technique and the simulations for one selection. Destroyed in
// reverse: simulations, technique, renderer (the GL objects go with the context current).
struct World {
  scene::SceneSpec spec;
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::ShadowTechnique> technique;
  std::unique_ptr<render::FrameSimulation> simulation;

  void make_technique() {
    renderer->set_shadow_technique(nullptr);
    technique.reset();
    const auto it = spec.effects.find(scene::Subsystem::kShadows);
    if (it != spec.effects.end() && !it->second.automatic) {
      technique = render::make_shadow_technique(it->second.variant, render::shadow_settings_for(it->second.variant, spec));
    }
    renderer->set_shadow_technique(technique.get());
  }

  void clear() {
    simulation.reset();
    if (renderer != nullptr) renderer->set_shadow_technique(nullptr);
    technique.reset();
    renderer.reset();
  }

  void build(render::Platform& platform, const render::Mesh& mesh, const scene::SceneSpec& s) {
    clear();
    spec = s;
    render::RendererOptions ro;
    ro.time_passes = true;
    renderer = std::make_unique<render::Renderer>(platform, spec, mesh, ro);
    make_technique();
    if (spec.calls_for(scene::Subsystem::kPhysics) || spec.calls_for(scene::Subsystem::kParticles)) {
      simulation = render::make_scene_simulation(platform, spec, *renderer);
    }
  }
};

}  // namespace

std::string LiveOptions::validate() const {
  if (frames < 1) return "frames: expected at least 1, got " + std::to_string(frames);
  if (evaluate_every < 1) return "evaluate every: expected at least 1 frame, got " + std::to_string(evaluate_every);
  return hysteresis.validate();
}

struct LiveEngine::Impl {
  LiveOptions o;
  std::unique_ptr<render::Platform> platform;
  std::string mesh_name;
  std::unique_ptr<render::Mesh> mesh;
  World world;
  std::string world_key;  // the spec the world was built for (JSON)
  std::vector<std::string> names;  // the `auto` subsystems the selector holds
  std::unique_ptr<fuzzy::Selector> selector;
  State state;
  std::map<scene::Subsystem, fuzzy::Hysteresis> hysteresis;
  // Per subsystem, the variants it left and at which evaluation (for oscillations).
  std::map<scene::Subsystem, std::vector<std::pair<int, std::string>>> left;
  // Each variant's measured frame (the window's median) when it was last in place.
  std::map<std::pair<scene::Subsystem, std::string>, double> measured_with;
  // Each whole selection drawn in this scene: its window's median frame and CPU-side time,
  // the facts of a selection drawn before (not the models' what-if) when it is weighed again.
  std::map<State, std::pair<double, double>> measured_selection;
  int evaluations = 0;         // over every run
  std::int64_t animation = 0;  // the renderer's frame index, continuing over runs

  // The selector, the selection and its hysteresis for `autos`: kept while they are the
  // same subsystems, else started over at each one's lowest variant.
  void select_for(const std::vector<scene::Subsystem>& autos) {
    std::vector<std::string> wanted;
    for (scene::Subsystem s : autos) wanted.emplace_back(scene::subsystem_name(s));
    if (selector != nullptr && wanted == names) return;
    names = wanted;
    selector = std::make_unique<fuzzy::Selector>(fuzzy::Selector::load(o.kb_dir, names));
    state.clear();
    hysteresis.clear();
    left.clear();
    measured_with.clear();
    measured_selection.clear();
    for (scene::Subsystem s : autos) state[s] = ranked_variants(*selector, s, o.device).front();
    // Each subsystem's hysteresis holds its starting variant: leaving it takes a clear or a
    // steady win like any other switch.
    for (scene::Subsystem s : autos) {
      fuzzy::Hysteresis h(o.hysteresis);
      const std::vector<std::string> terms = selector->variants(std::string(scene::subsystem_name(s)));
      std::vector<double> held(terms.size(), 0.0);
      const std::string start = state.at(s);
      for (std::size_t t = 0; t < terms.size(); ++t) {
        const std::string id = scene::has_device(s) ? o.device + "." + terms[t] : terms[t];
        if (id == start) held[t] = 1.0;
      }
      h.update(held.data(), held.size());
      hysteresis.emplace(s, h);
    }
  }

  LiveRun run(const scene::SceneSpec& spec);
};

LiveEngine::LiveEngine(const LiveOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument("live: " + why);
  impl_->o = options;
  impl_->platform = render::create_platform(options.platform);
}

LiveEngine::~LiveEngine() = default;

LiveRun LiveEngine::run(const scene::SceneSpec& spec) { return impl_->run(spec); }

LiveRun run_live(const scene::SceneSpec& spec, const LiveOptions& o) { return LiveEngine(o).run(spec); }

LiveRun LiveEngine::Impl::run(const scene::SceneSpec& spec) {
  const scene::Features features = scene::features(spec);
  std::vector<scene::Subsystem> autos;
  for (const scene::ActiveSubsystem& a : features.active) {
    if (a.choice.automatic) autos.push_back(a.subsystem);
  }
  if (autos.empty()) throw std::invalid_argument("live: the spec leaves no subsystem to `auto`: nothing to select");
  select_for(autos);

  LiveRun run;
  run.budget_ms = 1000.0 / spec.budget_fps;
  run.models_note = o.models != nullptr
                        ? "selections not drawn: " + o.models_file + " scaled to the drawn frame"
                        : "no models: only the selection in place has loads";
  {
    // A new scene (or the first): the world rebuilt for it with the selection in place.
    const scene::SceneSpec now = with_state(spec, state);
    const std::string key = scene::to_json_text(now);
    if (key != world_key) {
      const Clock::time_point t0 = Clock::now();
      world.clear();
      if (mesh == nullptr || mesh_name != spec.mesh) {
        mesh = std::make_unique<render::Mesh>(render::load_mesh(spec.mesh));
        mesh_name = spec.mesh;
      }
      world.build(*platform, *mesh, now);
      world_key = key;
      run.scene_change_ms = ms_since(t0);
      // What was measured and left belongs to the old scene: a return in the new one is no
      // oscillation, and the old frames say nothing of the new.
      left.clear();
      measured_with.clear();
      measured_selection.clear();
    }
  }
  render::Platform* const platform_ptr = platform.get();
  const render::Mesh& mesh_ref = *mesh;
  render::FrameStats stats;
  std::vector<double> window_ms, window_cpu;
  double pending_stall = 0;
  std::vector<int> switch_evaluations;
  for (int i = 0; i < o.frames; ++i) {
    LiveFrame f;
    f.frame = i;
    f.stall_ms = pending_stall;
    pending_stall = 0;
    double step_ms = 0;
    if (world.simulation != nullptr) {
      const render::SimulationStep st = world.simulation->step(animation, *world.renderer);
      f.physics_ms = st.physics_ms;
      f.particles_ms = st.particles_ms;
      step_ms = st.physics_ms + st.particles_ms;
      if (st.objects_moved && world.technique != nullptr) {
        const Clock::time_point t0 = Clock::now();
        world.make_technique();  // its setup bakes the casters (shadow_technique.h)
        step_ms += ms_since(t0);
      }
    }
    world.renderer->render_frame(animation++, stats);
    f.frame_ms = step_ms + stats.frame_ms + f.stall_ms;
    for (const auto& [sub, v] : world.spec.effects) {
      const std::string q = scene::qualified_name(sub, v.variant);
      if (q.rfind("physics.cpu.", 0) == 0) f.cpu_ms += f.physics_ms;
      if (q.rfind("particles.cpu.", 0) == 0) f.cpu_ms += f.particles_ms;
      if (q == "reflection.medium") f.cpu_ms += stats.reflection_ms;
    }
    for (const auto& [sub, v] : state) f.selection[std::string(scene::subsystem_name(sub))] = v;
    if (f.frame_ms > run.budget_ms) ++run.over_budget;
    window_ms.push_back(f.frame_ms - f.stall_ms);  // the loads are the steady frames'
    window_cpu.push_back(f.cpu_ms);

    if ((i + 1) % o.evaluate_every == 0 && i + 1 < o.frames) {
      f.evaluated = true;
      ++run.evaluations;
      ++evaluations;
      const double now_ms = median(window_ms), now_cpu = median(window_cpu);
      for (const auto& [sub, v] : state) measured_with[{sub, v}] = now_ms;
      measured_selection[state] = {now_ms, now_cpu};
      window_ms.clear();
      window_cpu.clear();
      DecideOptions d;
      d.kb_dir = o.kb_dir;
      d.device = o.device;
      d.explain = o.explain;
      d.max_evaluations = 1;
      d.start = state;
      d.frame_source_name = "live";
      std::optional<double> predicted_now;
      if (o.models != nullptr) {
        const model::FramePrediction p = model::predict_frame(*o.models, spec, state);
        if (p.unmodelled.empty() && p.frame_ms > 0) predicted_now = p.frame_ms;
      }
      d.frame_source = [&](const State& sel) {
        DecideOptions::FrameTime t;
        if (const auto m = measured_selection.find(sel); m != measured_selection.end()) {
          t.frame_ms = m->second.first;
          t.cpu_ms = m->second.second;
          return t;
        }
        if (o.models == nullptr || !predicted_now) {
          t.unavailable = o.models == nullptr ? "a selection not drawn, and no models" : "no model for the drawn frame";
          return t;
        }
        const model::FramePrediction p = model::predict_frame(*o.models, spec, sel);
        if (!p.unmodelled.empty()) {
          for (const std::string& u : p.unmodelled) t.unavailable += (t.unavailable.empty() ? "" : ", ") + u;
          return t;
        }
        const double scale = now_ms / *predicted_now;
        t.frame_ms = p.frame_ms * scale;
        for (const model::PartPrediction& part : p.parts) {
          if (part.cpu_side && part.modelled) t.cpu_ms += part.cost.frame_ms * scale;
        }
        return t;
      };
      // A selection's frame by the pessimistic estimate the guard below uses.
      const auto expected_upper_ms = [&](const State& sel) -> std::optional<double> {
        if (const auto m = measured_selection.find(sel); m != measured_selection.end()) return m->second.first;
        if (o.models == nullptr || !predicted_now) return std::nullopt;
        const model::FramePrediction p = model::predict_frame(*o.models, spec, sel);
        if (!p.unmodelled.empty() || p.high_ms <= 0) return std::nullopt;
        return p.high_ms * now_ms / *predicted_now;
      };
      run.last_decision = decide(spec, d);
      State next = state;
      for (const SubsystemDecision& sd : run.last_decision.subsystems) {
        if (sd.fixed) continue;
        for (const auto& [name, fv] : sd.facts) f.facts[sd.subsystem + "." + name] = fv.value;
        const fuzzy::SubsystemSelection& sel = sd.selection;
        const scene::Subsystem sub = *scene::parse_subsystem(sd.subsystem);
        if (sel.terms.empty()) continue;
        const int held = hysteresis.at(sub).update(sel.memberships.data(), sel.memberships.size());
        if (held < 0) continue;
        const std::string& term = sel.terms[static_cast<std::size_t>(held)];
        const std::string pick = scene::has_device(sub) ? o.device + "." + term : term;
        // The rules alternating (a variant over the budget is left, the lighter frame brings
        // it back): a return to a variant left within the last 3 evaluations whose frame was
        // measured over the budget when last in place is held off.
        bool returning_to_over = false;
        if (auto it = left.find(sub); it != left.end() && pick != state.at(sub)) {
          for (const auto& [evaluation, variant] : it->second) {
            const auto m = measured_with.find({sub, variant});
            if (variant == pick && evaluations - evaluation <= 3 && m != measured_with.end() &&
                m->second > run.budget_ms) {
              returning_to_over = true;
            }
          }
        }
        if (returning_to_over) {
          ++run.held_back;
          continue;
        }
        // Keeping the frame rate up: a selection that fits the budget is not left for one
        // whose frame is expected over it (measured, if drawn before in this scene; else the
        // upper end of its prediction interval, scaled to the drawn frame). The rules weigh
        // fuzzy loads; this guard keeps a probe past the budget from being drawn at all, which
        // the next evaluation would undo. Without models a selection not drawn is not judged.
        State trial = next;
        trial[sub] = pick;
        if (pick != state.at(sub) && now_ms <= run.budget_ms) {
          const std::optional<double> expected = expected_upper_ms(trial);
          if (expected && *expected > run.budget_ms) {
            ++run.held_fitting;
            continue;
          }
        }
        next[sub] = pick;
      }
      if (next != state) {
        bool only_shadows = true;
        for (const auto& [sub, v] : next) {
          if (state.at(sub) != v && sub != scene::Subsystem::kShadows) only_shadows = false;
        }
        const Clock::time_point t0 = Clock::now();
        world.spec = with_state(spec, next);
        if (only_shadows) {
          world.make_technique();
        } else {
          world.build(*platform_ptr, mesh_ref, world.spec);
        }
        const double stall = ms_since(t0);
        pending_stall = stall;
        for (const auto& [sub, v] : next) {
          if (state.at(sub) == v) continue;
          auto& history = left[sub];
          for (const auto& [evaluation, variant] : history) {
            if (variant == v && evaluations - evaluation <= 3) {
              ++run.oscillations;
              break;
            }
          }
          history.emplace_back(evaluations, state.at(sub));
          run.switches.push_back({i + 1, std::string(scene::subsystem_name(sub)), state.at(sub), v, stall,
                                  only_shadows ? "shadow technique swapped" : "renderer and simulations rebuilt"});
        }
        switch_evaluations.push_back(run.evaluations);
        state = next;
        world_key = scene::to_json_text(world.spec);
      }
    }
    run.frames.push_back(std::move(f));
  }
  // Settling: bursts of switches (evaluations with switches no more than the hysteresis's
  // streak apart), each from its first switch to its last, plus one interval.
  std::vector<double> settles;
  for (std::size_t b = 0; b < switch_evaluations.size();) {
    std::size_t e = b;
    while (e + 1 < switch_evaluations.size() &&
           switch_evaluations[e + 1] - switch_evaluations[e] <= o.hysteresis.consecutive) {
      ++e;
    }
    settles.push_back(static_cast<double>((switch_evaluations[e] - switch_evaluations[b] + 1) * o.evaluate_every));
    b = e + 1;
  }
  if (!settles.empty()) {
    double sum = 0;
    for (double s : settles) sum += s;
    run.mean_settle_frames = sum / static_cast<double>(settles.size());
  }
  std::vector<double> all;
  for (const LiveFrame& f : run.frames) all.push_back(f.frame_ms);
  run.median_frame_ms = median(all);
  for (const auto& [sub, v] : state) run.final_selection[std::string(scene::subsystem_name(sub))] = v;
  if (o.keep_image) run.image = world.renderer->read_image();
  return run;
}

std::vector<LiveScenarioRun> run_live_scenarios(const std::vector<Scenario>& scenarios, const LiveOptions& o) {
  std::vector<LiveScenarioRun> out;
  for (const Scenario& sc : scenarios) {
    LiveEngine engine(o);
    const scene::Subsystem sub = *scene::parse_subsystem(sc.subsystem);
    LiveScenarioRun r;
    r.id = sc.id;
    r.subsystem = sc.subsystem;
    std::vector<std::pair<const ScenarioStep*, bool>> order;
    for (const auto& st : sc.steps) order.push_back({&st, false});
    for (auto it = sc.steps.rbegin(); it != sc.steps.rend(); ++it) order.push_back({&*it, true});
    for (const auto& [st, reverse] : order) {
      scene::SceneSpec spec = st->spec;
      spec.effects[sub] = scene::EffectChoice{true, ""};
      LiveStepRun step;
      step.claim = st->claim;
      step.reverse = reverse;
      step.expected = st->expected;
      step.run = engine.run(spec);
      const auto it = step.run.final_selection.find(sc.subsystem);
      step.settled = it != step.run.final_selection.end() ? it->second : "";
      const std::size_t dot = step.settled.find('.');
      const std::string level = dot != std::string::npos ? step.settled.substr(dot + 1) : step.settled;
      step.agrees = !step.expected.empty() && level == step.expected;
      r.steps.push_back(std::move(step));
    }
    out.push_back(std::move(r));
  }
  return out;
}

LiveSummary summarize_live(const std::vector<LiveScenarioRun>& runs) {
  LiveSummary out;
  std::vector<double> stalls, settles;
  for (const LiveScenarioRun& sc : runs) {
    for (const LiveStepRun& st : sc.steps) {
      const LiveRun& r = st.run;
      out.judged += st.expected.empty() ? 0 : 1;
      out.agree += st.agrees ? 1 : 0;
      out.oscillations += r.oscillations;
      out.held_back += r.held_back;
      out.held_fitting += r.held_fitting;
      out.over_budget += r.over_budget;
      out.frames += static_cast<int>(r.frames.size());
      out.switches += static_cast<int>(r.switches.size());
      for (const LiveSwitch& w : r.switches) stalls.push_back(w.stall_ms);
      if (!r.switches.empty()) settles.push_back(r.mean_settle_frames);
    }
  }
  out.median_stall_ms = median(stalls);
  for (double x : settles) out.mean_settle_frames += x / static_cast<double>(settles.size());
  return out;
}

std::string live_summary_line(const LiveSummary& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "Settled on the thesis's selection at %d of %d steps; %d oscillations; %d of %d frames over the "
                "budget; %d switches, median stall %.1f ms; settled in %.1f frames on average after a change; "
                "held off: %d returns to a variant measured over the budget, %d switches from a frame within the "
                "budget to one expected over it.",
                s.agree, s.judged, s.oscillations, s.over_budget, s.frames, s.switches, s.median_stall_ms,
                s.mean_settle_frames, s.held_back, s.held_fitting);
  return buf;
}

std::string live_steps_markdown(const std::vector<LiveScenarioRun>& runs) {
  std::ostringstream table;
  table << "| scenario | step | direction | thesis | live engine settled on | frames over budget | switches (stall) | "
           "oscillations | settled in |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const LiveScenarioRun& sc : runs) {
    for (const LiveStepRun& st : sc.steps) {
      const LiveRun& r = st.run;
      std::string sw;
      for (const LiveSwitch& w : r.switches) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s%s -> %s (%.0f ms)", sw.empty() ? "" : "; ", w.from.c_str(), w.to.c_str(),
                      w.stall_ms);
        sw += buf;
      }
      table << "| " << sc.id << " | " << st.claim << " | " << (st.reverse ? "reverse" : "forward") << " | "
            << (st.expected.empty() ? "-" : st.expected) << " | " << st.settled << (st.agrees ? "" : " (differs)")
            << " | " << r.over_budget << " of " << r.frames.size() << " | " << (sw.empty() ? "-" : sw) << " | "
            << r.oscillations << " | "
            << (r.switches.empty() ? "-" : std::to_string(static_cast<int>(r.mean_settle_frames)) + " frames")
            << " |\n";
    }
  }
  return table.str();
}

}  // namespace frameplan::validate
