#include "frameplan/validate/report.h"

#include "frameplan/validate/live.h"
#include "frameplan/validate/tune.h"
#include "frameplan/validate/thresholds.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace frameplan::validate {
namespace {

namespace fs = std::filesystem;

std::string ms(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string fps(double frame_ms) {
  if (!std::isfinite(frame_ms) || frame_ms <= 0) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", 1000.0 / frame_ms);
  return buf;
}

std::string or_none(const std::string& s) { return s.empty() ? "(no rule fired)" : s; }
std::string or_nothing_fits(const std::string& s) { return s.empty() ? "(none within budget)" : s; }

// A table cell's text: a '|' would split the cell.
std::string cell(std::string s) {
  for (char& c : s) {
    if (c == '|') c = '/';
    if (c == '\n') c = ' ';
  }
  return s;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
}

// The thesis's count thresholds re-derived from the measurements (thresholds.h).
void thresholds_section(std::ostream& md, const std::vector<CountThreshold>& rows) {
  md << "## Thresholds re-derived on this machine\n\n";
  md << "For each level the thesis says is used up to some count: the largest measured count "
        "at which it still meets the frame budget here (every smaller measured count meeting "
        "it too), from the measured frame times in its subsystem's reference scene. Physics and "
        "particle rows are one simulation step, judged alone against the budget. The shadow "
        "algorithms' crossovers are in the validation report (`frameplan validate --report`).\n\n";
  md << "| variant | thesis | here | measured by count |\n|---|---|---|---|\n";
  for (const CountThreshold& t : rows) {
    std::string here = t.here < 0    ? "not measured on this machine"
                       : t.here == 0 ? "none of the measured counts"
                                     : "up to " + std::to_string(t.here) + " " + t.quantity;
    std::string fps_list;
    for (const auto& [count, f] : t.fps) {
      char cell[48];
      if (t.quantity == "lights") {
        std::snprintf(cell, sizeof cell, "%s%d: %.0f FPS", fps_list.empty() ? "" : ", ", count, f);
      } else {  // one simulation step: its time is what the frame pays
        std::snprintf(cell, sizeof cell, "%s%d: %.3f ms", fps_list.empty() ? "" : ", ", count, 1000.0 / f);
      }
      fps_list += cell;
    }
    md << "| " << t.variant << " | " << t.source << " | " << here << " | "
       << (fps_list.empty() ? "-" : fps_list) << " |\n";
  }
  md << "\n";
}

// The replay, crossover and rule-analysis sections.
void replay_sections(std::ostream& md, const ReplayReport& report,
                     const std::vector<RuleAnalysis>& rules, const ReportContext& c) {
  md << "## Replay of the transition scenarios (mode " << c.mode << ")\n\n";
  md << "Rule verification (thesis facts give the thesis's selection): " << report.verified
     << " of " << report.steps << " steps";
  if (report.failed > 0) md << ", " << report.failed << " FAILED";
  if (report.not_applicable > 0) {
    md << ", " << report.not_applicable
       << " not applicable (the knowledge base reads facts the thesis's steps do not give)";
  }
  md << ". Selections with this machine's loads agree with the thesis: model "
     << report.model_agrees << ", real " << report.real_agrees << " of " << report.steps
     << " steps. Oscillations with hysteresis: " << report.oscillations << ".\n\n";
  md << "A rule can match the thesis and still be wrong on this machine: each step shows the "
        "selection from this machine's predicted (model) and measured (real) load beside the "
        "best quality that meets the frame budget. n/a: no model for that variant, or this "
        "build cannot render it.\n\n";
  for (const ScenarioResult& s : report.scenarios) {
    md << "## " << s.id << " (" << s.subsystem << ")\n\n";
    md << "| step | order | condition | thesis | with thesis facts | verified | model selection | "
          "model best fit | real selection | real best fit | alternatives: predicted ms / "
          "measured ms |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const StepResult& r : s.steps) {
      std::string alts;
      for (const Alternative& a : r.alternatives) {
        alts += (alts.empty() ? "" : "; ") + a.variant + " " + ms(a.predicted_ms) + " / " +
                ms(a.measured_ms) + " (" + fps(a.measured_ms) + " FPS)";
      }
      md << "| " << r.claim << " | " << (r.reverse ? "reverse" : "forward") << " | " << r.condition
         << " | " << r.expected << " | " << or_none(r.thesis_selection) << " | "
         << (!r.thesis_applicable ? "n/a" : r.thesis_match ? "yes" : "**NO**") << " | "
         << (r.model.available ? or_none(r.model.selection) : "-") << " | "
         << (r.model.available ? or_nothing_fits(r.model.best_that_fits) : "-") << " | "
         << (r.real.available ? or_none(r.real.selection) : "-") << " | "
         << (r.real.available ? or_nothing_fits(r.real.best_that_fits) : "-") << " | " << alts
         << " |\n";
    }
    md << "\n";
  }
  if (c.crossovers != nullptr && !c.crossovers->variants.empty()) {
    const CrossoverTable& t = *c.crossovers;
    md << "## Crossovers on this machine\n\n";
    md << "Predicted FPS of each shadow algorithm by dynamic light count (" << c.crossover_scene
       << ", from the models). The thesis's thresholds: Chan & Durand up to 8 lights with "
          "near casters, shadow mapping from 3 to 13 with far casters, Chan & Durand from 14 "
          "(T4.2; C3-C6).\n\n";
    md << "| lights |";
    for (const std::string& v : t.variants) md << " " << v << " |";
    md << " fastest |\n|---|";
    for (std::size_t i = 0; i <= t.variants.size(); ++i) md << "---|";
    md << "\n";
    for (std::size_t l = 0; l < t.frame_ms.size(); ++l) {
      md << "| " << l + 1 << " |";
      std::size_t best = 0;
      for (std::size_t v = 0; v < t.variants.size(); ++v) {
        md << " " << fps(t.frame_ms[l][v]) << " |";
        if (t.frame_ms[l][v] < t.frame_ms[l][best]) best = v;
      }
      md << " " << t.variants[best] << " |\n";
    }
    md << "\n";
    if (t.crossovers.empty()) {
      md << "No crossover between 1 and " << t.frame_ms.size()
         << " lights: the order of the algorithms does not change with the light count "
            "here.\n\n";
    } else {
      for (const Crossover& x : t.crossovers) {
        md << "- " << x.faster_after << " overtakes " << x.slower_before << " at " << x.lights
           << " lights.\n";
      }
      md << "\n";
    }
  }
  if (!rules.empty()) {
    md << "## Rule-base analysis\n\n";
    md << "Each knowledge base evaluated over a grid of its input space: where no rule fires "
          "(gaps), where rules with different conclusions fire about equally (conflicts), and "
          "where more demand (lights, objects, particles, load) raises the selected quality "
          "(monotonicity).\n\n";
    md << "| knowledge base | grid points | gaps | conflicts | monotonicity "
          "|\n|---|---|---|---|---|\n";
    for (const RuleAnalysis& a : rules) {
      char share[32];
      std::snprintf(share, sizeof share, "%.1f%%", a.points ? 100.0 * a.gaps / a.points : 0.0);
      md << "| " << a.subsystem << " | " << a.points << " | " << a.gaps << " (" << share << ") | "
         << a.conflicts << " | " << a.monotonicity << " |\n";
    }
    md << "\n| knowledge base | finding | facts | detail |\n|---|---|---|---|\n";
    for (const RuleAnalysis& a : rules) {
      for (const RuleFinding& f : a.examples) {
        md << "| " << a.subsystem << " | " << f.kind << " | " << f.where << " | " << f.detail
           << " |\n";
      }
    }
    md << "\n";
  }
  if (!c.best_fit.empty()) {
    md << "## The best quality that meets the budget, over a grid of scenes\n\n"
       << "Each knowledge base deciding as `frameplan select` does, from the fact database over "
       << (c.models_file.empty() ? std::string("the models") : c.models_file)
       << " (the loads of the frame with the selection in place): the share of scenes where it selects "
          "the highest-ranked of its variants whose frame meets the budget (the lowest where none does); "
       << (c.measured_frames_from.empty() ? std::string("the frames predicted")
                                          : "the frames measured in " + c.measured_frames_from +
                                                " where they have the scene, else predicted")
       << ".\n\n"
       << "| knowledge base | scenes | best fit | no rule fired | rules alternate | a miss |\n"
          "|---|---|---|---|---|---|\n";
    for (const BestFitAgreement& b : c.best_fit) {
      char share[32];
      std::snprintf(share, sizeof share, "%.0f%%", 100 * b.share());
      md << "| " << b.subsystem << " | " << b.scenes << " | " << b.agree << " (" << share << ") | "
         << b.no_rule_fired << " | " << b.unsettled << " | ";
      if (!b.examples.empty()) {
        const BestFitMiss& m = b.examples.front();
        md << m.scene << ": " << (m.selected.empty() ? "no rule fired" : m.selected) << ", best " << m.best;
      }
      md << " |\n";
    }
    md << "\n";
  }
  if (c.comparison != nullptr && c.comparison->columns.size() == 2) {
    md << "## Knowledge bases side by side: " << c.comparison->columns[0].label << " and "
       << c.comparison->columns[1].label << "\n\n"
       << comparison_markdown(*c.comparison) << "\n";
  }
}


void figure_section(std::ostream& md, const FigureSet& set) {
  for (const FigureSpec& f : set.figures) {
    md << "### " << f.thesis << ": " << f.title << "\n\n";
    md << "![" << f.title << "](figures/" << f.file << ".svg)\n\n";
    md << f.caption << " Data: [" << f.file << ".dat](figures/" << f.file
       << ".dat), gnuplot script: [" << f.file << ".gp](figures/" << f.file << ".gp).\n\n";
  }
  if (!set.missing.empty()) {
    md << "Not drawn:\n\n";
    for (const MissingFigure& m : set.missing) {
      md << "- " << m.thesis << " " << m.title << ": " << m.why << ".\n";
    }
    md << "\n";
  }
}

void claims_section(std::ostream& md, const std::vector<ClaimVerdict>& claims) {
  int holds = 0, fails = 0, na = 0;
  for (const ClaimVerdict& c : claims) {
    (c.verdict == Verdict::kHolds ? holds : c.verdict == Verdict::kDoesNotHold ? fails : na) += 1;
  }
  md << "## The thesis's claims on this machine\n\n";
  md << "Each claim of CLAIMS.md judged from this machine's measured frame times (never from "
        "the models): "
     << holds << " hold, " << fails << " do not hold, " << na << " are not measurable here.\n\n";
  md << "| claim | statement | verdict | figure | measured | test |\n|---|---|---|---|---|---|\n";
  for (const ClaimVerdict& c : claims) {
    md << "| " << c.id << " | " << cell(c.statement) << " | **" << verdict_name(c.verdict)
       << "** | " << cell(c.figure) << " | " << cell(c.measured) << " | " << cell(c.how) << " |\n";
  }
  md << "\n";
}

void tables_section(std::ostream& md, const std::vector<ReportTable>& tables) {
  md << "## Tables 4.2-4.13 with this machine's numbers\n\n";
  for (const ReportTable& t : tables) {
    md << "### " << t.id << ": " << t.title << "\n\n" << t.note << "\n\n|";
    for (const std::string& h : t.header) md << " " << cell(h) << " |";
    md << "\n|";
    for (std::size_t i = 0; i < t.header.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& row : t.rows) {
      md << "|";
      for (const std::string& c : row) md << " " << cell(c) << " |";
      md << "\n";
    }
    md << "\n";
  }
}

std::string clean_dir(const std::string& dir) {
  std::string d = fs::path(dir).lexically_normal().string();
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  if (d.empty() || d == "." || d == "/") {
    throw std::invalid_argument("report folder \"" + dir + "\": expected a folder of its own");
  }
  return d;
}

}  // namespace

// The text says "this machine" for the machine the rows were measured on: where that is
// another machine than the one writing it, it says so at the top and "the measured
// machine" throughout.
std::string for_the_reader(std::string md, const ReportContext& c) {
  if (c.written_on.empty()) return md;
  const std::string from = "this machine", to = "the measured machine";
  for (std::size_t at = md.find(from); at != std::string::npos; at = md.find(from, at + to.size())) {
    md.replace(at, from.size(), to);
  }
  const std::size_t header = md.find("\n\n");
  if (header != std::string::npos) {
    md.insert(header + 2, "Written on " + c.written_on + ", not on the machine the rows were measured on (" +
                              c.machine + "): every figure below is that machine's.\n\n");
  }
  return md;
}

namespace {

// One figure per direction: median and p95 error against k, for the calibration and the
// two baselines that stay on the chart (the fresh fit's errors, in the table, run off it).
FigureSet transfer_figures(const std::vector<TransferCurve>& curves) {
  FigureSet out;
  int n = 0;
  for (const TransferCurve& t : curves) {
    FigureSpec f;
    f.file = "fig_calibration_transfer_" + std::to_string(++n);
    f.thesis = "Calibration";
    f.title = "Moving the models: " + t.source_machine + " to " + t.target_machine;
    f.caption = "Error of predicting the target machine's other drawn frames (|predicted - measured| / "
                "measured, %) against the number of calibration rows k, from " + t.source + " to " + t.target +
                " (`frameplan calibrate --evaluate`).";
    f.xlabel = "calibration rows k";
    f.ylabel = "error (%)";
    f.log_x = true;
    const auto series = [&](const std::string& title, double model::TransferPoint::*field) {
      FigureSeries s{title, {}, false, {}};
      for (const model::TransferPoint& p : t.points) s.points.emplace_back(p.k, 100 * (p.*field));
      f.series.push_back(std::move(s));
    };
    series("calibrated, median", &model::TransferPoint::method_median);
    series("calibrated, p95", &model::TransferPoint::method_p95);
    series("one global scale, median", &model::TransferPoint::global_median);
    series("one global scale, p95", &model::TransferPoint::global_p95);
    series("source unchanged, median", &model::TransferPoint::unchanged_median);
    series("source unchanged, p95", &model::TransferPoint::unchanged_p95);
    out.figures.push_back(std::move(f));
  }
  return out;
}

// The X-* scenarios in the live engine: what ran, the figures, the table of steps and the
// summary.
void live_section(std::ostream& md, const std::vector<LiveScenarioRun>& runs, const std::string& about,
                  const FigureSet& figures) {
  md << "## The live engine (Figs 5.4-5.16)\n\n"
     << "Every X-* scenario run in the live engine on this machine: each step a scene the engine "
        "renders and simulates frame after frame while the selector picks the scenario's subsystem "
        "from the frames just drawn, and the renderer switches to it. "
     << about << "\n\n";
  figure_section(md, figures);
  md << live_steps_markdown(runs) << "\n" << live_summary_line(summarize_live(runs)) << "\n\n";
}

void transfer_section(std::ostream& md, const std::vector<TransferCurve>& curves, const FigureSet& figures) {
  bool fresh = false;
  for (const TransferCurve& t : curves) {
    for (const model::TransferPoint& p : t.points) fresh = fresh || p.fresh_median > 0 || p.fresh_p95 > 0;
  }
  md << "## Moving the models to another machine\n\n"
        "`frameplan calibrate` adapts one machine's models to another from a few of its frames "
        "(docs/calibration.md). Here each shipped dataset is the other's target: the source's "
        "models calibrated on k rows the design chooses from the target's, and every other "
        "target row predicted. Beside it, the source unchanged and one global scale fitted on "
        "the same k rows"
     << (fresh ? ", and a fresh fit on those rows alone (a frame it cannot predict counts as 100%)"
               : " (`frameplan calibrate --evaluate SOURCE TARGET` adds a fresh fit on those rows alone)")
     << ".\n\n";
  figure_section(md, figures);
  char line[320];
  for (const TransferCurve& t : curves) {
    md << "From " << t.source_machine << " (" << t.source << ") to " << t.target_machine << " (" << t.target
       << "), median / p95:\n\n"
       << "| k | rows predicted | calibrated | source unchanged | one global scale |" << (fresh ? " fresh fit on the k |" : "")
       << "\n|---|---|---|---|---|" << (fresh ? "---|" : "") << "\n";
    for (const model::TransferPoint& p : t.points) {
      std::snprintf(line, sizeof line, "| %d | %d | %.1f%% / %.1f%% | %.1f%% / %.1f%% | %.1f%% / %.1f%% |", p.k,
                    p.predicted_rows, 100 * p.method_median, 100 * p.method_p95, 100 * p.unchanged_median,
                    100 * p.unchanged_p95, 100 * p.global_median, 100 * p.global_p95);
      md << line;
      if (fresh) {
        std::snprintf(line, sizeof line, " %.0f%% / %.0f%% |", 100 * p.fresh_median, 100 * p.fresh_p95);
        md << line;
      }
      md << "\n";
    }
    md << "\n";
  }
}

}  // namespace

std::string report_markdown(const ReportInputs& in, const ReportParts& parts) {
  const ReportContext& c = in.context;
  std::ostringstream md;
  md << "# frameplan report: the thesis's tables, figures and claims on this machine\n\n";
  md << "Machine: " << c.machine << ". ";
  if (in.measurements != nullptr) {
    md << "Measurements: " << in.measurements->source << " (" << in.measurements->points().size()
       << " frame-time summaries; reference scene " << in.measurements->reference().describe()
       << "). ";
  } else {
    md << "Measurements: none given. ";
  }
  md << "Models: " << (c.models_file.empty() ? "none" : c.models_file)
     << ". Revision: " << c.git_revision << ".\n\n";
  if (!c.drift.empty()) md << "Drift while measuring: " << c.drift << ".\n\n";
  if (in.measurements != nullptr) {
    claims_section(md, parts.claims);
    tables_section(md, parts.tables);
    thresholds_section(md, count_thresholds(*in.measurements));
  } else {
    md << "No performance data: the claims, tables and measured figures need `--perf CSV` or "
          "`--db FILE`.\n\n";
  }
  md << "## Figures\n\n";
  md << "Drawn by gnuplot from the measurements (Figs 4.3-4.15 analogue)";
  if (in.replay != nullptr) md << " and from the closed-loop replay (Figs 5.4-5.16 analogue)";
  md << ".\n\n";
  figure_section(md, parts.thesis_figures);
  if (in.replay != nullptr) figure_section(md, parts.replay_figures);
  if (in.live != nullptr) live_section(md, *in.live, in.live_about, parts.live_figures);
  md << "## Accuracy against time\n\n";
  if (in.accuracy.empty()) {
    md << (in.accuracy_note.empty() ? "No accuracy data given." : in.accuracy_note) << "\n\n";
  } else {
    figure_section(md, parts.accuracy_figures);
    for (const AccuracySubsystem& a : in.accuracy) {
      md << "| " << a.subsystem << " variant | error | " << cell(a.cost_measure)
         << " |\n|---|---|---|\n";
      for (const AccuracyPoint& p : a.points) {
        char e[32], t[32];
        std::snprintf(e, sizeof e, "%.4g", p.error);
        std::snprintf(t, sizeof t, "%.3f", p.cost_ms);
        md << "| " << p.variant << " | " << e << " | " << t << " |\n";
      }
      md << "\n";
    }
  }
  if (!in.transfer.empty()) transfer_section(md, in.transfer, parts.transfer_figures);
  if (in.replay != nullptr) replay_sections(md, *in.replay, in.rules, c);
  return for_the_reader(md.str(), c);
}

std::string report_markdown(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                            const ReportContext& c) {
  std::ostringstream md;
  md << "# frameplan validation: the thesis's transition scenarios\n\n";
  md << "Machine: " << c.machine << ". Mode: " << c.mode
     << ". Models: " << (c.models_file.empty() ? "none" : c.models_file)
     << ". Revision: " << c.git_revision << ".\n\n";
  if (!c.drift.empty()) md << "Drift while measuring: " << c.drift << ".\n\n";
  replay_sections(md, report, rules, c);
  return for_the_reader(md.str(), c);
}

ReportParts report_parts(const ReportInputs& in, const std::map<std::string, std::string>& screenshots) {
  ReportParts parts;
  if (in.measurements != nullptr) {
    parts.claims = evaluate_claims(*in.measurements, in.accuracy);
    TableOptions t;
    t.models = in.models;
    t.screenshots = screenshots;
    t.screenshots_requested = in.screenshots.enabled;
    parts.tables = thesis_tables(*in.measurements, t);
    parts.thesis_figures = thesis_figures(*in.measurements);
  }
  if (in.replay != nullptr) parts.replay_figures = replay_figures(*in.replay);
  if (in.live != nullptr) parts.live_figures = live_figures(*in.live);
  parts.accuracy_figures = accuracy_figures(in.accuracy);
  parts.transfer_figures = transfer_figures(in.transfer);
  return parts;
}

std::set<std::string> configurations_read(const ReportInputs& in) {
  if (in.measurements == nullptr) return {};
  const Measurements& m = *in.measurements;
  m.trace_reads();
  report_markdown(in, report_parts(in));
  std::string scene;  // the map-size series is read from the measurements before the report

  map_size_series(m, scene);
  return m.reads();
}

ReportParts write_report_folder(const ReportInputs& in, const std::string& dir_in) {
  const std::string dir = clean_dir(dir_in);
  const std::string gnuplot = in.gnuplot.empty() ? find_gnuplot() : in.gnuplot;
  const fs::path final_dir(dir), tmp(dir + ".tmp"), old(dir + ".old");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "figures", ec);
  if (ec) throw std::runtime_error(tmp.string() + ": cannot create the report folder: " + ec.message());
  ReportParts parts;
  try {
    std::map<std::string, std::string> screenshots;
    if (in.screenshots.enabled) screenshots = render_screenshots(in.screenshots, tmp.string());
    parts = report_parts(in, screenshots);
    std::vector<FigureSpec> all = parts.thesis_figures.figures;
    all.insert(all.end(), parts.replay_figures.figures.begin(), parts.replay_figures.figures.end());
    all.insert(all.end(), parts.live_figures.figures.begin(), parts.live_figures.figures.end());
    all.insert(all.end(), parts.accuracy_figures.figures.begin(),
               parts.accuracy_figures.figures.end());
    all.insert(all.end(), parts.transfer_figures.figures.begin(), parts.transfer_figures.figures.end());
    draw_figures(all, (tmp / "figures").string(), gnuplot);
    const std::string md = report_markdown(in, parts);
    write_file(tmp / "report.md", md);
    write_file(tmp / "index.html", markdown_to_html(md));
    // Swap in: DIR -> DIR.old, DIR.tmp -> DIR, then drop DIR.old.
    fs::remove_all(old, ec);
    if (fs::exists(final_dir)) fs::rename(final_dir, old);
    fs::rename(tmp, final_dir);
  } catch (...) {
    fs::remove_all(tmp, ec);
    if (!fs::exists(final_dir, ec) && fs::exists(old, ec)) fs::rename(old, final_dir, ec);
    throw;
  }
  fs::remove_all(old, ec);
  return parts;
}

void write_report(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                  const ReportContext& context, const std::string& dir) {
  ReportInputs in;
  in.context = context;
  in.replay = &report;
  in.rules = rules;
  write_report_folder(in, dir);
}

}  // namespace frameplan::validate
