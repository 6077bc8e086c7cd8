#include "frameplan/validate/decide.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "frameplan/fuzzy/fll.h"

#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/scene/features.h"
#include "frameplan/validate/replay.h"

namespace frameplan::validate {
namespace {

using State = std::map<scene::Subsystem, std::string>;  // subsystem -> variant id

struct Missing {
  std::string fact, subsystem, why;
};

std::string ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f ms", v);
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string describe(const State& state) {
  std::string out;
  for (const auto& [s, v] : state) {
    out += (out.empty() ? "" : ", ") + scene::qualified_name(s, v);
  }
  return out.empty() ? "no subsystem decided" : out;
}

struct Auto {
  scene::Subsystem subsystem;
  std::string name;
  std::vector<std::string> variants;  // ids (device-prefixed where the subsystem has one), lowest quality first
  std::vector<std::string> needed;
};

// The frame with `state` in place, from the models: its time and CPU-side share, or why
// there is none (a variant without a model).
struct Frame {
  double frame_ms = std::nan("");
  double cpu_ms = 0;
  std::string unmodelled;
};

Frame predict(const model::ModelsFile& models, const scene::SceneSpec& spec, const State& state) {
  const model::FramePrediction p = model::predict_frame(models, spec, state);
  Frame f;
  if (!p.unmodelled.empty()) {
    for (const std::string& u : p.unmodelled) f.unmodelled += (f.unmodelled.empty() ? "" : ", ") + u;
    return f;
  }
  f.frame_ms = p.frame_ms;
  for (const model::PartPrediction& part : p.parts) {
    if (part.cpu_side && part.modelled) f.cpu_ms += part.cost.frame_ms;
  }
  return f;
}

}  // namespace

std::vector<std::string> ranked_variants(const fuzzy::Selector& selector, scene::Subsystem subsystem,
                                         const std::string& device) {
  std::vector<std::string> out;
  for (const std::string& term : selector.variants(std::string(scene::subsystem_name(subsystem)))) {
    out.push_back(scene::has_device(subsystem) ? device + "." + term : term);
  }
  std::stable_sort(out.begin(), out.end(), [&](const std::string& x, const std::string& y) {
    return scene::quality_rank(subsystem, x).value_or(0) < scene::quality_rank(subsystem, y).value_or(0);
  });
  return out;
}

Decision decide(const scene::SceneSpec& spec, const DecideOptions& o) {
  const scene::Features features = scene::features(spec);
  const std::map<std::string, double> scene_facts = features.facts();
  std::vector<Auto> autos;
  std::vector<std::string> names;
  for (const scene::ActiveSubsystem& a : features.active) {
    if (!a.choice.automatic) continue;
    autos.push_back({a.subsystem, std::string(scene::subsystem_name(a.subsystem)), {}, {}});
    names.push_back(autos.back().name);
  }
  fuzzy::Selector selector = fuzzy::Selector::load(o.kb_dir, names);
  for (Auto& a : autos) {
    a.variants = ranked_variants(selector, a.subsystem, o.device);
    a.needed = selector.facts_needed(a.name);
  }
  // The facts a user may give: the scene's and those any knowledge base in the folder
  // reads (a name outside them is a typo, not a fact to ignore). Read only to check given
  // facts.
  std::set<std::string> known;
  if (!o.given.empty()) {
    for (const auto& [k, v] : scene_facts) known.insert(k);
    for (scene::Subsystem sub : scene::kAllSubsystems) {
      const std::string file = fuzzy::knowledge_base_path(o.kb_dir, std::string(scene::subsystem_name(sub)));
      if (!std::filesystem::exists(file)) continue;
      for (const fuzzy::InputVariable& v : fuzzy::read_knowledge_base_file(file).inputs) known.insert(v.name);
    }
  }
  for (const auto& [name, value] : o.given) {
    if (known.count(name) != 0) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw std::invalid_argument("--facts: \"" + name + "\" is no fact the knowledge bases in " + o.kb_dir +
                                " read or the scene has; known: " + list);
  }

  const double budget_ms = 1000.0 / spec.budget_fps;
  // The frame with a selection in place: measured in the renderer (--measure) or predicted
  // from the models. `how` words the facts' details.
  const bool external = static_cast<bool>(o.frame_source);
  const bool measured_source = o.measure && !external;
  const bool have_source = external || measured_source || o.models != nullptr;
  const std::string source_name = external ? o.frame_source_name : measured_source ? "measured" : "models";
  const std::string how = external ? " (" + o.frame_source_name + ") for " : measured_source ? " measured for " : " predicted for ";
  const std::string from = external || measured_source ? "" : " (" + o.models_file + ")";
  std::map<State, Frame> measured_frames;
  const auto frame_of = [&](const State& state) -> Frame {
    if (external) {
      const DecideOptions::FrameTime t = o.frame_source(state);
      return Frame{t.frame_ms, t.cpu_ms, t.unavailable};
    }
    if (!measured_source) return predict(*o.models, spec, state);
    if (auto it = measured_frames.find(state); it != measured_frames.end()) return it->second;
    Frame f;
    scene::SceneSpec with = spec;
    for (const auto& [s, v] : state) with.effects[s] = scene::EffectChoice{false, v};
    try {
      const MeasuredFrame m = measure_frame(with, o.platform, o.repetition);
      f.frame_ms = m.frame_ms;
      f.cpu_ms = m.cpu_side_ms;
    } catch (const std::invalid_argument& e) {
      f.unmodelled = e.what();
    }
    return measured_frames[state] = f;
  };
  // Why a frame the facts need cannot be had, in its source's words.
  const auto unavailable = [&](const Frame& f) {
    return external ? o.frame_source_name + ": " + f.unmodelled
           : measured_source ? "not measurable: " + f.unmodelled
                             : o.models_file + " has no model for " + f.unmodelled;
  };
  static const std::set<std::string> kLoadFacts = {"gpu_load", "cpu_load", "cpu_can_help",
                                                   "others_need_resources", "higher_overburdens",
                                                   "smoothness_drop"};
  static const std::string kLoadAt = "load_at_";
  // Each subsystem's facts for the frame with `state` in place; `missing` collects what no
  // source gives.
  const auto facts_for = [&](const Auto& a, const State& state, std::vector<Missing>& missing) {
    std::map<std::string, FactValue> out;
    Frame now, top;
    bool predicted = false;
    for (const std::string& fact : a.needed) {
      if (auto g = o.given.find(fact); g != o.given.end()) {
        out[fact] = {g->second, "given", ""};
        continue;
      }
      if (auto s = scene_facts.find(fact); s != scene_facts.end()) {
        out[fact] = {s->second, "scene", ""};
        continue;
      }
      // load_at_<term>: the frame with this subsystem at that variant, over the budget.
      const std::string at_term = fact.rfind(kLoadAt, 0) == 0 ? fact.substr(kLoadAt.size()) : "";
      std::string at_variant;
      if (!at_term.empty()) {
        const std::string id = scene::has_device(a.subsystem) ? o.device + "." + at_term : at_term;
        if (std::find(a.variants.begin(), a.variants.end(), id) != a.variants.end()) at_variant = id;
      }
      const bool derivable = kLoadFacts.count(fact) != 0 || !at_variant.empty();
      if (!derivable || !have_source) {
        missing.push_back({fact, a.name,
                           !derivable ? (at_term.empty() ? "no source derives it"
                                                         : "\"" + at_term + "\" is no variant its knowledge base selects")
                                      : "no models: " + o.models_problem});
        continue;
      }
      if (!at_variant.empty()) {
        State at = state;
        at[a.subsystem] = at_variant;
        const Frame f = frame_of(at);
        if (!f.unmodelled.empty()) {
          missing.push_back({fact, a.name, unavailable(f)});
          continue;
        }
        out[fact] = {f.frame_ms / budget_ms, source_name,
                     ms(f.frame_ms) + how + "the frame with " + describe(at) + from + " over the " +
                         ms(budget_ms) + " budget"};
        continue;
      }
      if (!predicted) {
        predicted = true;
        now = frame_of(state);
        State with_top = state;
        with_top[a.subsystem] = a.variants.back();
        top = frame_of(with_top);
      }
      const bool needs_top = fact == "higher_overburdens" || fact == "smoothness_drop";
      const Frame& f = needs_top ? top : now;
      if (!f.unmodelled.empty()) {
        missing.push_back({fact, a.name, unavailable(f)});
        continue;
      }
      State top_state = state;
      top_state[a.subsystem] = a.variants.back();
      const std::string frame = "the frame with " + describe(needs_top ? top_state : state);
      const double gpu = now.frame_ms / budget_ms, cpu = now.cpu_ms / budget_ms;
      FactValue v{0, source_name, ""};
      if (fact == "gpu_load") {
        v.value = gpu;
        v.detail = ms(now.frame_ms) + how + frame + from + " over the " + ms(budget_ms) + " budget";
      } else if (fact == "cpu_load") {
        v.value = cpu;
        v.detail = ms(now.cpu_ms) + " of CPU-side parts" + how + frame + from + " over the " + ms(budget_ms) +
                   " budget";
      } else if (fact == "cpu_can_help") {
        v.value = cpu < 0.8 ? 1.0 : 0.0;
        v.detail = "cpu_load " + num(cpu) + (cpu < 0.8 ? " < 0.8" : " >= 0.8");
      } else if (fact == "others_need_resources") {
        v.value = gpu > 1 ? 1.0 : 0.0;
        v.detail = "gpu_load " + num(gpu) + (gpu > 1 ? " > 1" : " <= 1");
      } else if (fact == "higher_overburdens") {
        v.value = top.frame_ms > budget_ms ? 1.0 : 0.0;
        v.detail = ms(top.frame_ms) + how + frame + from +
                   (top.frame_ms > budget_ms ? ", over the " : ", within the ") + ms(budget_ms) + " budget";
      } else {  // smoothness_drop
        v.value = top.frame_ms > 1000.0 / 30.0 ? 1.0 : 0.0;
        v.detail = ms(top.frame_ms) + how + frame + from +
                   (top.frame_ms > 1000.0 / 30.0 ? ", below 30 FPS" : ", 30 FPS or more");
      }
      out[fact] = v;
    }
    return out;
  };

  Decision d;
  State state;
  for (const Auto& a : autos) {
    const auto given = o.start.find(a.subsystem);
    const bool known = given != o.start.end() &&
                       std::find(a.variants.begin(), a.variants.end(), given->second) != a.variants.end();
    state[a.subsystem] = known ? given->second : a.variants.front();
  }
  std::vector<State> seen = {state};
  std::map<std::string, std::map<std::string, FactValue>> facts_of;
  std::map<std::string, fuzzy::SubsystemSelection> selection_of;
  const bool loop = have_source && !autos.empty();
  for (int e = 0; e < std::max(1, o.max_evaluations); ++e) {
    ++d.evaluations;
    std::vector<Missing> missing;
    std::map<std::string, std::map<std::string, FactValue>> round_facts;
    for (const Auto& a : autos) round_facts[a.name] = facts_for(a, state, missing);
    if (!missing.empty()) {
      // One line per fact (and reason), naming the subsystems that need it.
      std::vector<std::pair<std::string, std::string>> order;
      std::map<std::pair<std::string, std::string>, std::string> needers;
      for (const Missing& m : missing) {
        const std::pair<std::string, std::string> key{m.fact, m.why};
        if (needers.count(key) == 0) order.push_back(key);
        std::string& list = needers[key];
        list += (list.empty() ? "" : ", ") + m.subsystem;
      }
      std::string text = "facts no source gives (tried --facts, the scene and ";
      text += external ? "the " + o.frame_source_name + " frames):"
              : measured_source ? "a measured run):"
              : o.models != nullptr ? "the models file " + o.models_file + "):" : "the models):";
      for (const auto& key : order) {
        text += "\n  " + key.first + ", needed by " + needers[key] + " (" + key.second + ")";
      }
      throw MissingFacts(text);
    }
    State next = state;
    for (const Auto& a : autos) {
      std::map<std::string, double> values;
      for (const auto& [k, v] : round_facts[a.name]) values[k] = v.value;
      fuzzy::SubsystemSelection sel = selector.select(a.name, values, o.explain);
      if (!sel.variant.empty()) {
        next[a.subsystem] = scene::has_device(a.subsystem) ? o.device + "." + sel.variant : sel.variant;
      }
      selection_of[a.name] = std::move(sel);
    }
    facts_of = std::move(round_facts);
    if (!loop || next == state) {
      state = next;
      break;
    }
    const auto again = std::find(seen.begin(), seen.end(), next);
    if (again != seen.end()) {
      // The rules alternate: keep the best of the alternating selections that meets the
      // budget (the highest summed quality rank), else the lightest frame.
      std::vector<State> cycle(again, seen.end());
      const State* best = nullptr;
      int best_rank = -1;
      double lightest = INFINITY;
      const State* light = nullptr;
      std::string alternatives;
      for (const State& s : cycle) {
        alternatives += (alternatives.empty() ? "" : " / ") + describe(s);
        const Frame f = frame_of(s);
        int rank = 0;
        for (const auto& [sub, v] : s) rank += scene::quality_rank(sub, v).value_or(0);
        if (std::isfinite(f.frame_ms) && f.frame_ms <= budget_ms && rank > best_rank) {
          best_rank = rank;
          best = &s;
        }
        if (std::isfinite(f.frame_ms) && f.frame_ms < lightest) {
          lightest = f.frame_ms;
          light = &s;
        }
      }
      const State chosen = best != nullptr ? *best : (light != nullptr ? *light : cycle.front());
      d.settled = false;
      d.note = "the rules alternate on this machine's loads between " + alternatives + "; kept " +
               describe(chosen) + (best != nullptr ? ", the best of them that meets the budget" : ", the lightest");
      if (chosen != state) {
        // The facts of the kept selection, so the explanation matches it.
        std::vector<Missing> unused;
        for (const Auto& a : autos) facts_of[a.name] = facts_for(a, chosen, unused);
        for (const Auto& a : autos) {
          std::map<std::string, double> values;
          for (const auto& [k, v] : facts_of[a.name]) values[k] = v.value;
          selection_of[a.name] = selector.select(a.name, values, o.explain);
        }
      }
      state = chosen;
      break;
    }
    seen.push_back(next);
    state = next;
    if (e + 1 == std::max(1, o.max_evaluations)) {
      d.settled = false;
      d.note = "no fixed point in " + std::to_string(d.evaluations) + " evaluations; kept the last, " +
               describe(state);
    }
  }
  if (have_source) {
    const Frame f = frame_of(state);
    if (std::isfinite(f.frame_ms)) d.predicted_frame_ms = f.frame_ms;
  }
  for (const scene::ActiveSubsystem& a : features.active) {
    SubsystemDecision sd;
    sd.subsystem = std::string(scene::subsystem_name(a.subsystem));
    if (!a.choice.automatic) {
      sd.fixed = true;
      sd.variant = a.choice.variant;
    } else {
      const fuzzy::SubsystemSelection& sel = selection_of[sd.subsystem];
      sd.variant = sel.variant.empty() && d.settled ? "" : state.at(a.subsystem);
      const std::string pick =
          sel.variant.empty() ? "" : (scene::has_device(a.subsystem) ? o.device + "." + sel.variant : sel.variant);
      if (!d.settled && pick != sd.variant) sd.rules_pick = pick.empty() ? "(no rule fired)" : pick;
      sd.selection = sel;
      sd.in_frame = state.at(a.subsystem);
      sd.facts = facts_of[sd.subsystem];
    }
    d.subsystems.push_back(std::move(sd));
  }
  return d;
}

}  // namespace frameplan::validate
