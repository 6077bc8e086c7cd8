#include "frameplan/validate/rule_analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "frameplan/fuzzy/engine.h"
#include "frameplan/fuzzy/explanation.h"
#include "frameplan/fuzzy/fcl.h"
#include "frameplan/fuzzy/fll.h"
#include "frameplan/fuzzy/selector.h"
#include "frameplan/scene/catalog.h"

namespace frameplan::validate {
namespace {

// A level's own load (load_at_<term>, a re-tuned knowledge base's fact).
bool is_level_load(const std::string& name) { return name.rfind("load_at_", 0) == 0; }

bool is_demand_axis(const std::string& name) {
  return name == "lights" || name == "dynamic_lights" || name == "objects" ||
         name == "particle_count" || name == "gpu_load" || name == "cpu_load" || is_level_load(name);
}

// "... then shadows is chan_durand ..." -> "chan_durand" (the first conclusion).
std::string conclusion_of(const std::string& rule_text) {
  const std::size_t then = rule_text.find(" then ");
  if (then == std::string::npos) return "";
  const std::size_t is = rule_text.find(" is ", then + 6);
  if (is == std::string::npos) return "";
  const std::size_t start = is + 4;
  const std::size_t end = rule_text.find_first_of(" ,;", start);
  return rule_text.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

std::string describe(const fuzzy::Engine& e, const std::vector<double>& x) {
  std::string out;
  char buf[64];
  for (std::size_t i = 0; i < x.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%s=%g", out.empty() ? "" : " ", e.input_name(i).c_str(),
                  x[i]);
    out += buf;
  }
  return out;
}

}  // namespace

std::vector<RuleAnalysis> analyze_rules(const std::string& kb_dir,
                                        const std::vector<std::string>& subsystems,
                                        const RuleAnalysisOptions& options) {
  std::vector<RuleAnalysis> out;
  for (const std::string& name : subsystems) {
    const fuzzy::KnowledgeBase kb = fuzzy::read_knowledge_base_file(fuzzy::knowledge_base_path(kb_dir, name));
    fuzzy::Engine engine = fuzzy::Engine::compile(kb);
    const int output = engine.output_index(name);
    const auto subsystem = scene::parse_subsystem(name);
    RuleAnalysis a;
    a.subsystem = name;
    // Axes.
    std::vector<std::vector<double>> axes;
    for (std::size_t i = 0; i < engine.input_count(); ++i) {
      const fuzzy::InputVariable* v = kb.find_input(engine.input_name(i));
      std::vector<double> values;
      const std::string& input = engine.input_name(i);
      if (v->minimum == 0 && v->maximum == 1) {
        values = {0, 1};
      } else if ((input == "lights" || input == "dynamic_lights") &&
                 v->maximum - v->minimum <= 100) {
        // Light counts are whole numbers and the thesis's thresholds sit one light apart.
        for (double l = std::ceil(v->minimum); l <= v->maximum; ++l) values.push_back(l);
      } else {
        for (int k = 0; k < options.points_per_axis; ++k) {
          values.push_back(v->minimum +
                           (v->maximum - v->minimum) * k / (options.points_per_axis - 1));
        }
        if (is_level_load(input)) {
          // The level's decision sits at its terms' break points, which an even spacing
          // would step over: sample them too.
          for (const fuzzy::Term& t : v->terms) {
            const std::vector<double> xy = fuzzy::term_vertices(t);
            for (std::size_t p = 0; p + 1 < xy.size(); p += 2) {
              if (xy[p] >= v->minimum && xy[p] <= v->maximum) values.push_back(xy[p]);
            }
          }
          std::sort(values.begin(), values.end());
          values.erase(std::unique(values.begin(), values.end()), values.end());
        }
      }
      axes.push_back(values);
    }
    // Walk the grid with an odometer; remember each point's selected rank for the
    // monotonicity check along demand axes.
    const std::size_t n = axes.size();
    std::vector<std::size_t> index(n, 0);
    std::map<std::vector<std::size_t>, int> rank_at;
    std::map<std::vector<std::size_t>, std::string> term_at;
    std::vector<double> x(n), outputs(engine.output_count());
    auto add_example = [&](const char* kind, const std::string& where, const std::string& detail,
                           long long count) {
      if (count <= options.examples_per_kind) a.examples.push_back({kind, where, detail});
    };
    while (true) {
      for (std::size_t i = 0; i < n; ++i) x[i] = axes[i][index[i]];
      ++a.points;
      engine.evaluate(x.data(), outputs.data());
      const double crisp = outputs[static_cast<std::size_t>(output)];
      if (std::isnan(crisp)) {
        ++a.gaps;
        add_example("gap", describe(engine, x), "no rule fires", a.gaps);
        rank_at[index] = -1;
      } else {
        const fuzzy::TermChoice c = engine.choose_term(static_cast<std::size_t>(output), crisp);
        const std::string term =
            engine.term_name(static_cast<std::size_t>(output), static_cast<std::size_t>(c.best));
        const std::string id = subsystem && scene::has_device(*subsystem) ? "cpu." + term : term;
        rank_at[index] = subsystem ? scene::quality_rank(*subsystem, id).value_or(-1) : -1;
        term_at[index] = term;
        const fuzzy::Explanation ex = engine.explain(x.data());
        for (std::size_t r1 = 0; r1 < ex.rules.size(); ++r1) {
          for (std::size_t r2 = r1 + 1; r2 < ex.rules.size(); ++r2) {
            const auto& p = ex.rules[r1];
            const auto& q = ex.rules[r2];
            if (p.strength < options.conflict_floor || q.strength < options.conflict_floor)
              continue;
            if (std::fabs(p.strength - q.strength) > options.conflict_margin) continue;
            const std::string cp = conclusion_of(p.text), cq = conclusion_of(q.text);
            if (cp == cq) continue;
            ++a.conflicts;
            char buf[160];
            std::snprintf(buf, sizeof buf, "rule %d (%s, %.2f) and rule %d (%s, %.2f) -> %s",
                          p.number, cp.c_str(), p.strength, q.number, cq.c_str(), q.strength,
                          term.c_str());
            add_example("conflict", describe(engine, x), buf, a.conflicts);
          }
        }
      }
      // Monotonicity against the previous point along each demand axis.
      for (std::size_t i = 0; i < n; ++i) {
        if (index[i] == 0 || !is_demand_axis(engine.input_name(i))) continue;
        std::vector<std::size_t> prev = index;
        --prev[i];
        const int before = rank_at[prev], now = rank_at[index];
        if (before >= 0 && now > before) {
          ++a.monotonicity;
          add_example("monotonicity", describe(engine, x),
                      "more " + engine.input_name(i) + " raises quality: " + term_at[prev] +
                          " -> " + term_at[index],
                      a.monotonicity);
        }
      }
      std::size_t k = 0;
      while (k < n && ++index[k] == axes[k].size()) index[k++] = 0;
      if (k == n) break;
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace frameplan::validate
