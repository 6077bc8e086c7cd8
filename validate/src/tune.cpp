#include "frameplan/validate/tune.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "frameplan/fuzzy/selector.h"
#include "frameplan/model/composition.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/validate/decide.h"

namespace frameplan::validate {
namespace {

// The load facts' range and the half-width of the ramp between `fits` and `overburdens`:
// narrow, so that the selection changes within a percent of the threshold, and not a
// step, so that a load on the threshold blends the two neighbouring levels.
constexpr double kLoadRange = 3.0;
constexpr double kRamp = 0.005;

std::string fmt(const char* f, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string term_of(scene::Subsystem s, const std::string& variant) {
  if (!scene::has_device(s)) return variant;
  const std::size_t dot = variant.find('.');
  return dot == std::string::npos ? variant : variant.substr(dot + 1);
}

struct Sample {
  double load;  // predicted
  bool fits;    // measured
};

int misjudged(const std::vector<Sample>& samples, double threshold) {
  int n = 0;
  for (const Sample& x : samples) n += (x.load <= threshold) != x.fits ? 1 : 0;
  return n;
}

// The threshold on the predicted load that misjudges the fewest measured scenes, moved
// from the budget line (1.0) no further than the measurements demand: within the best
// interval between two measured loads, the point nearest 1.0, kept a ramp's half-width
// inside it so that both neighbours stay on their side.
double choose_threshold(const std::vector<Sample>& samples) {
  std::vector<double> loads = {0.5, 2.0};  // the threshold stays within [0.5, 2]
  for (const Sample& x : samples) {
    if (x.load > 0.5 && x.load < 2.0) loads.push_back(x.load);
  }
  std::sort(loads.begin(), loads.end());
  loads.erase(std::unique(loads.begin(), loads.end()), loads.end());
  double best = 1.0;
  int best_wrong = misjudged(samples, 1.0);
  for (std::size_t i = 1; i < loads.size(); ++i) {
    const double lo = loads[i - 1], hi = loads[i];
    const double c = hi - lo > 2 * kRamp ? std::clamp(1.0, lo + kRamp, hi - kRamp) : 0.5 * (lo + hi);
    const int w = misjudged(samples, c);
    if (w < best_wrong || (w == best_wrong && std::abs(c - 1.0) < std::abs(best - 1.0))) {
      best = c;
      best_wrong = w;
    }
  }
  return best;
}

// "1-2, 4, 8-12" from whole numbers.
std::string ranges(const std::set<int>& values) {
  std::string out;
  for (auto it = values.begin(); it != values.end();) {
    const int first = *it;
    int last = first;
    auto next = std::next(it);
    while (next != values.end() && *next == last + 1) {
      last = *next;
      ++next;
    }
    out += (out.empty() ? "" : ", ") + std::to_string(first) + (last > first ? "-" + std::to_string(last) : "");
    it = next;
  }
  return out;
}

std::string load_fuzzify(const LevelThreshold& l, const std::string& evidence) {
  std::ostringstream f;
  const double t = l.threshold;
  f << "FUZZIFY load_at_" << l.term << "\n"
    << "  RANGE := (0.000 .. " << fmt("%.3f", kLoadRange) << ");\n"
    << "  // fits below " << fmt("%.3f", t) << ": " << evidence << "\n"
    << "  TERM fits := (0.000, 1.000) (" << fmt("%.3f", t - kRamp) << ", 1.000) (" << fmt("%.3f", t + kRamp)
    << ", 0.000);\n"
    << "  TERM overburdens := (" << fmt("%.3f", t - kRamp) << ", 0.000) (" << fmt("%.3f", t + kRamp)
    << ", 1.000) (" << fmt("%.3f", kLoadRange) << ", 1.000);\n"
    << "END_FUZZIFY\n\n";
  return f.str();
}

std::string evidence_of(const LevelThreshold& l, const std::string& source) {
  if (l.measured == 0) {
    return "the budget line; " + (source.empty() ? std::string("no measurements given") : source) +
           " has no tuning scene measured at " + l.term;
  }
  std::string e = "of the " + std::to_string(l.measured) + " tuning scenes measured at " + l.term + " (" +
                  std::to_string(l.measured_fit) + " met the budget)";
  if (l.threshold == 1.0) {
    return "the budget line, which misjudges " + std::to_string(l.wrong_at_budget) + " " + e;
  }
  return "misjudges " + std::to_string(l.wrong_at_threshold) + " " + e + ", the budget line " +
         std::to_string(l.wrong_at_budget) + " (the models predict this level " +
         (l.threshold < 1.0 ? "lighter" : "heavier") + " than measured near the budget)";
}

}  // namespace

std::vector<TunedKnowledgeBase> tune(const TuneOptions& o) {
  if (o.models == nullptr) throw std::invalid_argument("tune needs a models file");
  std::vector<scene::Subsystem> subsystems = o.subsystems;
  if (subsystems.empty()) subsystems.assign(scene::kAllSubsystems.begin(), scene::kAllSubsystems.end());
  std::vector<TunedKnowledgeBase> out;
  for (scene::Subsystem s : subsystems) {
    const std::string name(scene::subsystem_name(s));
    const fuzzy::Selector thesis = fuzzy::Selector::load(o.thesis_kb_dir, {name});
    const std::vector<std::string> variants = ranked_variants(thesis, s);
    if (variants.size() < 2) {
      throw std::invalid_argument(fuzzy::knowledge_base_path(o.thesis_kb_dir, name) +
                                  ": selects fewer than two variants; nothing to tune");
    }
    // The cascade's levels (octree_sse stands apart: only where every light is static).
    std::vector<std::string> cascade;
    std::string static_top;
    for (const std::string& v : variants) {
      if (v == "octree_sse") {
        static_top = v;
      } else {
        cascade.push_back(v);
      }
    }
    if (cascade.size() < 2) {
      throw std::invalid_argument(fuzzy::knowledge_base_path(o.thesis_kb_dir, name) +
                                  ": selects fewer than two variants open to dynamic lights; nothing to tune");
    }

    const std::vector<scene::SceneSpec> grid = best_fit_grid(s);
    TunedKnowledgeBase kb;
    kb.subsystem = name;
    std::vector<std::string> above(cascade.begin() + 1, cascade.end());
    if (!static_top.empty()) above.push_back(static_top);
    std::map<std::string, std::map<std::string, std::set<int>>> best_where;  // level -> resolution -> lights
    // Where each level is the best fit, by resolution (and light kind where the grid has both).
    const auto band = [](const scene::SceneSpec& spec) {
      return std::to_string(spec.width) + "x" + std::to_string(spec.height) +
             (spec.dynamic_lights == 0 && spec.static_lights > 0 ? " static" : "");
    };
    std::vector<std::string> resolutions;
    for (const scene::SceneSpec& spec : grid) {
      const std::string best = best_fit_variant(*o.models, o.measured, spec, s, variants);
      best_where[best][band(spec)].insert(spec.static_lights + spec.dynamic_lights);
      if (std::find(resolutions.begin(), resolutions.end(), band(spec)) == resolutions.end()) {
        resolutions.push_back(band(spec));
      }
    }
    const auto where_text = [&](const std::string& v) {
      std::string t;
      for (const std::string& r : resolutions) {
        const auto& by = best_where[v];
        const auto it = by.find(r);
        t += (t.empty() ? "" : "; ") + r + ": " + (it == by.end() ? "none" : "lights " + ranges(it->second));
      }
      return t;
    };
    for (const std::string& v : above) {
      LevelThreshold l;
      l.term = term_of(s, v);
      std::vector<Sample> samples;
      for (const scene::SceneSpec& spec : grid) {
        if (v == "octree_sse" && spec.dynamic_lights > 0) continue;
        const std::optional<double> measured = o.measured ? o.measured->frame_ms(spec, s, v) : std::nullopt;
        if (!measured) continue;
        const model::FramePrediction p = model::predict_frame(*o.models, spec, {{s, v}});
        if (!p.unmodelled.empty()) continue;
        const double budget = 1000.0 / spec.budget_fps;
        samples.push_back({p.frame_ms / budget, *measured <= budget});
      }
      l.measured = static_cast<int>(samples.size());
      for (const Sample& x : samples) l.measured_fit += x.fits ? 1 : 0;
      l.threshold = choose_threshold(samples);
      l.wrong_at_budget = misjudged(samples, 1.0);
      l.wrong_at_threshold = misjudged(samples, l.threshold);
      l.best_fit_where = where_text(v);
      kb.levels.push_back(l);
    }

    // The file.
    std::ostringstream f;
    const std::string thesis_file =
        fuzzy::knowledge_base_path(o.thesis_kb_label.empty() ? o.thesis_kb_dir : o.thesis_kb_label, name);
    f << "// frameplan knowledge base: " << name << ", re-tuned to one machine by `frameplan tune`.\n"
      << "//\n"
      << "// Models: " << o.models_file << " (" << o.models->machine << ").\n"
      << "// Measured frames: " << (o.measured_source.empty() ? "none given" : o.measured_source) << ".\n"
      << "// Output terms and rule shape from " << thesis_file << ".\n"
      << "//\n"
      << "// Reads each level's own load (load_at_<term>: the frame with " << name
      << " at that level over the\n"
      << "// budget, from the models or a measured run) in place of the thesis's light counts,\n"
      << "// distances and current load, which cannot tell on their own which level meets the\n"
      << "// budget at another resolution, mesh or budget. Selects the highest level that fits;\n"
      << "// the lowest where none does. Regenerate it rather than editing it: its thresholds rest\n"
      << "// on the measurements named above.\n\n"
      << "FUNCTION_BLOCK " << name << "\n\nVAR_INPUT\n";
    if (!static_top.empty()) f << "  light_nature: REAL;  // 0 all lights static, 1 any light dynamic (F4)\n";
    for (const LevelThreshold& l : kb.levels) {
      f << "  load_at_" << l.term << ": REAL;  // the frame with " << name << " " << l.term << ", over the budget\n";
    }
    f << "END_VAR\n\nVAR_OUTPUT\n  " << name << ": REAL;\nEND_VAR\n\n";
    if (!static_top.empty()) {
      f << "FUZZIFY light_nature\n  RANGE := (0.000 .. 1.000);\n"
        << "  TERM stationary := (0.000, 1.000) (1.000, 0.000);\n"
        << "  TERM dynamic := (0.000, 0.000) (1.000, 1.000);\nEND_FUZZIFY\n\n";
    }
    for (const LevelThreshold& l : kb.levels) f << load_fuzzify(l, evidence_of(l, o.measured_source));
    f << "DEFUZZIFY " << name << "\n  RANGE := (-1.000 .. " << fmt("%.3f", static_cast<double>(variants.size()))
      << ");\n";
    for (std::size_t i = 0; i < variants.size(); ++i) {
      const double c = static_cast<double>(i);
      f << "  TERM " << term_of(s, variants[i]) << " := (" << fmt("%.3f", c - 1) << ", 0.000) ("
        << fmt("%.3f", c) << ", 1.000) (" << fmt("%.3f", c + 1) << ", 0.000);\n";
    }
    f << "  METHOD : COG;\n  ACCU : MAX;\n  DEFAULT := nan;  // no rule fired (the cascade covers every input)\n"
      << "END_DEFUZZIFY\n\n"
      << "RULEBLOCK " << name << "_rules\n  AND : MIN;\n  OR : MAX;\n  ACT : MIN;\n";
    int n = 0;
    const auto level = [&](const std::string& term) {
      for (const LevelThreshold& l : kb.levels) {
        if (l.term == term) return l;
      }
      return LevelThreshold{};
    };
    // Every level but the static one is open to scenes with a dynamic light, and to all
    // scenes where the static one overburdens.
    const std::string guard = static_top.empty() ? ""
                                                 : "(light_nature is dynamic or load_at_" +
                                                       term_of(s, static_top) + " is overburdens) and ";
    if (!static_top.empty()) {
      const std::string t = term_of(s, static_top);
      ++n;
      f << "  // RULE " << n << ": " << t << " where every light is static and it fits (thesis rule 1,\n"
        << "  // which asks only for static lights). Best fit on the tuning grid: " << where_text(static_top) << ".\n"
        << "  RULE " << n << " : if light_nature is stationary and load_at_" << t << " is fits then " << name
        << " is " << t << ";\n";
    }
    // Level i where it fits and every level above it overburdens (the lowest: where every
    // level above it overburdens): the highest level that fits, whatever the order of the
    // levels' costs, and exactly one rule at full strength away from the thresholds' ramps.
    for (std::size_t i = cascade.size(); i-- > 0;) {
      const std::string t = term_of(s, cascade[i]);
      std::string cond = i > 0 ? "load_at_" + t + " is fits" : "";
      std::string above_text;
      for (std::size_t j = i + 1; j < cascade.size(); ++j) {
        const std::string h = term_of(s, cascade[j]);
        cond += std::string(cond.empty() ? "" : " and ") + "load_at_" + h + " is overburdens";
        above_text += (above_text.empty() ? "" : ", ") + h;
      }
      ++n;
      f << "  // RULE " << n << ": " << t;
      if (i + 1 == cascade.size()) {
        f << ", the top level, where it fits (the thesis's top-level rules: \"does not overburden\").\n";
      } else if (i > 0) {
        f << " where it fits and " << above_text << " overburden (the thesis's \"the higher would overburden\").\n";
      } else {
        f << ", the lowest, where " << above_text << " overburden.\n";
      }
      f << "  // Best fit on the tuning grid: " << where_text(cascade[i]) << ".";
      if (i > 0) f << " Threshold " << fmt("%.3f", level(t).threshold) << ".";
      f << "\n  RULE " << n << " : if " << guard << cond << " then " << name << " is " << t << ";\n";
    }
    f << "END_RULEBLOCK\n\nEND_FUNCTION_BLOCK\n";
    kb.fcl = f.str();
    out.push_back(std::move(kb));
  }
  return out;
}

void write_tuned(const std::vector<TunedKnowledgeBase>& tuned, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const TunedKnowledgeBase& kb : tuned) {
    const std::filesystem::path file = std::filesystem::path(dir) / (kb.subsystem + ".fcl");
    const std::filesystem::path tmp = file.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary);
      out << kb.fcl;
      out.flush();
      if (!out) {
        std::filesystem::remove(tmp);
        throw std::runtime_error(file.string() + ": error while writing");
      }
    }
    std::filesystem::rename(tmp, file);
  }
}

KbColumn judge_knowledge_bases(const std::string& label, const std::string& kb_dir,
                               const model::ModelsFile& models, const std::string& models_file,
                               const MeasuredFrames* measured,
                               const std::vector<scene::Subsystem>& subsystems) {
  KbColumn c;
  c.label = label;
  c.kb_dir = kb_dir;
  std::vector<std::string> names;
  for (scene::Subsystem s : subsystems) names.emplace_back(scene::subsystem_name(s));
  c.rules = analyze_rules(kb_dir, names);
  for (scene::Subsystem s : subsystems) {
    c.grid.push_back(best_fit_agreement(kb_dir, models, models_file, s, best_fit_grid(s), 3, measured));
    c.held_out.push_back(best_fit_agreement(kb_dir, models, models_file, s, held_out_grid(s), 3, measured));
  }
  return c;
}

std::string comparison_markdown(const KbComparison& k) {
  std::ostringstream md;
  if (k.columns.size() != 2) return "";
  const KbColumn& a = k.columns[0];
  const KbColumn& b = k.columns[1];
  const auto share = [](const BestFitAgreement& g) {
    return std::to_string(g.agree) + "/" + std::to_string(g.scenes) + " (" + fmt("%.0f", 100 * g.share()) + "%)";
  };
  md << "| subsystem | tuning grid: " << a.label << " | " << b.label << " | held-out grid: " << a.label << " | "
     << b.label << " | gaps " << a.label << " / " << b.label << " | conflicts | monotonicity |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < a.grid.size() && i < b.grid.size(); ++i) {
    const RuleAnalysis* ra = i < a.rules.size() ? &a.rules[i] : nullptr;
    const RuleAnalysis* rb = i < b.rules.size() ? &b.rules[i] : nullptr;
    const auto pair = [&](long long RuleAnalysis::*field) {
      return (ra ? std::to_string(ra->*field) : "-") + " / " + (rb ? std::to_string(rb->*field) : "-");
    };
    md << "| " << a.grid[i].subsystem << " | " << share(a.grid[i]) << " | " << share(b.grid[i]) << " | "
       << share(a.held_out[i]) << " | " << share(b.held_out[i]) << " | " << pair(&RuleAnalysis::gaps) << " | "
       << pair(&RuleAnalysis::conflicts) << " | " << pair(&RuleAnalysis::monotonicity) << " |\n";
  }
  int ga = 0, gb = 0, ha = 0, hb = 0, n = 0, hn = 0;
  for (const auto& g : a.grid) ga += g.agree, n += g.scenes;
  for (const auto& g : b.grid) gb += g.agree;
  for (const auto& g : a.held_out) ha += g.agree, hn += g.scenes;
  for (const auto& g : b.held_out) hb += g.agree;
  md << "| all | " << ga << "/" << n << " | " << gb << "/" << n << " | " << ha << "/" << hn << " | " << hb << "/"
     << hn << " | | | |\n\n";
  md << "Best fit: the highest-ranked variant whose frame meets the budget (measured where the "
        "performance database has the scene, else predicted from "
     << k.models_file
     << "), the lowest where none does; each knowledge base decides as `frameplan select` does. Gaps, "
        "conflicts and monotonicity: the rule analysis on each knowledge base's own input grid.\n";
  if (a.replay_model_best_fit >= 0 || a.replay_real_best_fit >= 0) {
    md << "\nReplay of the transition scenarios (" << k.replay_steps
       << " steps, forward and reverse), steps whose selection is the best fit: ";
    std::string parts;
    if (a.replay_model_best_fit >= 0) {
      parts += "with the models' loads " + a.label + " " + std::to_string(a.replay_model_best_fit) + ", " +
               b.label + " " + std::to_string(b.replay_model_best_fit);
    }
    if (a.replay_real_best_fit >= 0) {
      parts += std::string(parts.empty() ? "" : "; ") + "with measured loads " + a.label + " " +
               std::to_string(a.replay_real_best_fit) + ", " + b.label + " " + std::to_string(b.replay_real_best_fit);
    }
    md << parts << ".\n";
  }
  return md.str();
}

}  // namespace frameplan::validate
