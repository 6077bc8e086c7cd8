// frameplan validate [--scenarios DIR] [--mode model|real|both] [--report DIR] [--json]
// Replays the thesis's transition scenarios through the selector with the thesis's facts
// (rule verification: exit 1 on a mismatch), this machine's predicted loads and its
// measured loads, and writes the report.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "default_models.h"
#include "frameplan/measure/heap.h"
#include "frameplan/measure/ruler.h"
#include "frameplan/validate/live.h"
#include "drift_json.h"
#include "live_json.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/validate/best_fit.h"
#include "frameplan/validate/report.h"
#include "frameplan/validate/tune.h"
#include "frameplan_version.h"
#include "llvmpipe_env.h"
#include "report_data.h"

namespace frameplan::cli {
namespace {

struct ValidateOptions {
  std::string scenarios = FRAMEPLAN_DATA_DIR "/scenarios";
  std::string kb = FRAMEPLAN_DATA_DIR "/knowledge";
  std::string models;  // "": the file fitted on this machine (default_models.h)
  std::string mode = "model", report, platform = "osmesa", resolution;
  std::string compare_kb;  // a second folder replayed and judged beside --kb
  bool json = false;
  ReportDataOptions data;  // the report's measurements, accuracy and screenshots
  int live_frames = 40;    // --mode live: frames per step
  int evaluate_every = 10;
};

nlohmann::json rule_json(const std::vector<validate::RuleAnalysis>& rules) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& a : rules) {
    nlohmann::json examples = nlohmann::json::array();
    for (const auto& f : a.examples) {
      examples.push_back({{"kind", f.kind}, {"facts", f.where}, {"detail", f.detail}});
    }
    out.push_back({{"knowledge_base", a.subsystem},
                   {"points", a.points},
                   {"gaps", a.gaps},
                   {"conflicts", a.conflicts},
                   {"monotonicity", a.monotonicity},
                   {"examples", examples}});
  }
  return out;
}

nlohmann::json best_fit_json(const std::vector<validate::BestFitAgreement>& all) {
  nlohmann::json out = nlohmann::json::array();
  for (const validate::BestFitAgreement& b : all) {
    nlohmann::json misses = nlohmann::json::array();
    for (const validate::BestFitMiss& m : b.examples) {
      misses.push_back({{"scene", m.scene}, {"selected", m.selected}, {"best", m.best}});
    }
    out.push_back({{"subsystem", b.subsystem},
                   {"scenes", b.scenes},
                   {"agree", b.agree},
                   {"share", b.share()},
                   {"no_rule_fired", b.no_rule_fired},
                   {"unsettled", b.unsettled},
                   {"measured", b.measured},
                   {"examples", misses}});
  }
  return out;
}

// "thesis" for the shipped folder, else the folder's name.
std::string kb_label(const std::string& dir) {
  std::error_code ec;
  if (std::filesystem::equivalent(dir, FRAMEPLAN_DATA_DIR "/knowledge", ec)) return "thesis";
  std::filesystem::path p(dir);
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

nlohmann::json comparison_json(const validate::KbComparison& k) {
  nlohmann::json out = nlohmann::json::array();
  for (const validate::KbColumn& c : k.columns) {
    out.push_back({{"label", c.label},
                   {"kb", c.kb_dir},
                   {"rule_analysis", rule_json(c.rules)},
                   {"tuning_grid", best_fit_json(c.grid)},
                   {"held_out_grid", best_fit_json(c.held_out)},
                   {"replay_model_best_fit", c.replay_model_best_fit},
                   {"replay_real_best_fit", c.replay_real_best_fit}});
  }
  return out;
}

// What a live validation ran: frames, evaluations, knowledge bases and where the what-ifs
// came from.
std::string live_about(const ValidateOptions& o, const validate::LiveOptions& lo) {
  return "Each step forward, then in reverse, " + std::to_string(lo.frames) + " frames each, the selector every " +
         std::to_string(lo.evaluate_every) + " frames (knowledge bases " + o.kb + "; what-ifs from " +
         lo.models_file + " scaled to the drawn frames). The thesis's selection beside the one the engine settled on.";
}

// --mode live: each X-* scenario forward and in reverse in the live engine (validate/live.h),
// one engine per scenario running on over its steps; each step judged by the variant the
// engine settled on after it.
int run_validate_live(const ValidateOptions& o) {
  // gnuplot draws the report's figures: missing, say so before the (long) runs.
  if (!o.report.empty()) validate::find_gnuplot();
  validate::LiveOptions lo;
  lo.kb_dir = o.kb;
  lo.platform = *render::parse_platform(o.platform);
  lo.frames = o.live_frames;
  lo.evaluate_every = o.evaluate_every;
  model::ModelsFile models;
  lo.models_file = models_file_or_default(o.models, std::cerr);
  models = model::read_models_file(lo.models_file);
  lo.models = &models;
  match_models_llvmpipe_threads(models, std::cerr);
  match_models_heap(models, std::cerr);
  const auto scenarios = validate::load_scenarios(o.scenarios);
  measure::HarnessOptions ruler_harness;
  ruler_harness.platform = lo.platform;
  measure::Drift drift;
  drift.before = measure::read_ruler(ruler_harness);
  const std::vector<validate::LiveScenarioRun> runs = validate::run_live_scenarios(scenarios, lo);
  drift.after = measure::read_ruler(ruler_harness);
  const validate::LiveSummary sum = validate::summarize_live(runs);
  if (!o.report.empty()) {
    // The same report `frameplan report` writes, plus the live engine's runs (one writer).
    ReportDataOptions data = o.data;
    data.platform = o.platform;
    const ReportData loaded = load_report_data(data, &models);
    validate::ReportInputs in;
    in.context.machine = loaded.have_measurements && !loaded.measurements.machine.empty()
                             ? loaded.measurements.machine
                             : (models.machine.empty() ? "this machine" : models.machine);
    in.context.mode = "live";
    in.context.models_file = lo.models_file;
    in.context.git_revision = FRAMEPLAN_GIT_REVISION;
    in.context.written_on = this_machine_unless(in.context.machine);
    in.context.drift = drift.line();
    in.live = &runs;
    in.live_about = live_about(o, lo);
    in.models = &models;
    attach_report_data(loaded, in);
    validate::write_report_folder(in, o.report);
  }
  if (o.json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const validate::LiveScenarioRun& sc : runs) {
      for (const validate::LiveStepRun& st : sc.steps) {
        const validate::LiveRun& r = st.run;
        steps.push_back({{"scenario", sc.id},
                         {"claim", st.claim},
                         {"reverse", st.reverse},
                         {"expected", st.expected},
                         {"settled", st.settled},
                         {"agrees", st.agrees},
                         {"frames", r.frames.size()},
                         {"over_budget", r.over_budget},
                         {"median_frame_ms", r.median_frame_ms},
                         {"budget_ms", r.budget_ms},
                         {"oscillations", r.oscillations},
                         {"held_back", r.held_back},
                         {"held_fitting", r.held_fitting},
                         {"mean_settle_frames", r.mean_settle_frames},
                         {"scene_change_ms", r.scene_change_ms},
                         {"switches", live_switches_json(r.switches)}});
      }
    }
    std::cout << nlohmann::json{{"mode", "live"},
                                {"steps", steps},
                                {"agree", sum.agree},
                                {"judged", sum.judged},
                                {"oscillations", sum.oscillations},
                                {"held_back", sum.held_back},
                                {"held_fitting", sum.held_fitting},
                                {"frames", sum.frames},
                                {"over_budget", sum.over_budget},
                                {"switches", sum.switches},
                                {"median_stall_ms", sum.median_stall_ms},
                                {"mean_settle_frames", sum.mean_settle_frames},
                                {"drift", drift_json(drift)}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << "# frameplan validation: the X-* scenarios in the live engine\n\n"
              << live_about(o, lo) << "\n\n"
              << validate::live_steps_markdown(runs) << "\n"
              << validate::live_summary_line(sum) << "\n\n"
              << "Drift while measuring: " << drift.line() << ".\n";
  }
  return kExitOk;
}

int run_validate(const ValidateOptions& given) {
  ValidateOptions o = given;
  if (o.mode == "live") return run_validate_live(o);
  // gnuplot draws the report's figures: missing, say so before the (long) replay.
  if (!o.report.empty()) validate::find_gnuplot();
  validate::ReplayOptions r;
  r.mode = o.mode == "real"   ? validate::Mode::kReal
           : o.mode == "both" ? validate::Mode::kBoth
                              : validate::Mode::kModel;
  r.kb_dir = o.kb;
  r.compare_kb_dir = o.compare_kb;
  r.platform = *render::parse_platform(o.platform);
  if (!o.resolution.empty()) {
    if (std::sscanf(o.resolution.c_str(), "%dx%d", &r.width, &r.height) != 2 || r.width < 1 ||
        r.height < 1 || r.width > 16384 || r.height > 16384) {
      throw std::invalid_argument("--resolution \"" + o.resolution +
                                  "\": expected WxH, e.g. 1920x1080");
    }
  }
  model::ModelsFile models;
  if (r.mode != validate::Mode::kReal) {
    o.models = models_file_or_default(o.models, std::cerr);
    models = model::read_models_file(o.models);
    r.models = &models;
    note_models_machine(models, std::cerr);
    if (r.mode == validate::Mode::kBoth) {
      match_models_llvmpipe_threads(models, std::cerr);
      match_models_heap(models, std::cerr);
    }
  } else {
    apply_heap_option(measure::kHeapResident);  // real runs alone: as `frameplan run` renders
  }
  const auto scenarios = validate::load_scenarios(o.scenarios);
  // The real runs' frames carry the machine's drift while they were measured: a ruler read
  // before and after them says how much.
  measure::HarnessOptions ruler_harness;
  ruler_harness.platform = r.platform;
  measure::Drift drift;
  if (r.mode != validate::Mode::kModel) drift.before = measure::read_ruler(ruler_harness);
  const validate::ReplayReport report = validate::replay(scenarios, r);
  if (r.mode != validate::Mode::kModel) {
    drift.after = measure::read_ruler(ruler_harness);
    std::cerr << "validate: " << drift.line() << "\n";
  }
  validate::ReportContext context{models.machine.empty() ? "this machine" : models.machine,
                                  o.mode,
                                  r.models ? o.models : "",
                                  FRAMEPLAN_GIT_REVISION,
                                  nullptr,
                                  "",
                                  {},
                                  "",
                                  nullptr,
                                  "",
                                  ""};
  context.written_on = this_machine_unless(context.machine);
  if (r.mode != validate::Mode::kModel) context.drift = drift.line();
  validate::CrossoverTable crossovers;
  if (r.models != nullptr) {
    // The scenarios' base scene: the thesis's room with the battleship, at their resolution.
    scene::SceneSpec base = scenarios.front().steps.front().spec;
    base.mesh = "battleship";
    crossovers = validate::shadow_crossovers(models, base);
    context.crossovers = &crossovers;
    context.crossover_scene =
        "battleship, " + std::to_string(base.width) + "x" + std::to_string(base.height);
  }
  std::vector<std::string> subsystems;
  for (scene::Subsystem s : scene::kAllSubsystems)
    subsystems.emplace_back(scene::subsystem_name(s));
  const std::vector<validate::RuleAnalysis> rules = validate::analyze_rules(o.kb, subsystems);
  // Beyond the replay's steps: how often each knowledge base, deciding over the models,
  // selects the best quality that meets the budget on a grid of scenes.
  // The best fit is judged on measured frames where this machine's measurements have the
  // scene, else on the predicted ones.
  std::vector<validate::BestFitAgreement>& best_fit = context.best_fit;
  validate::MeasuredFrames measured;
  std::vector<std::string> measured_from;
  validate::KbComparison comparison;
  if (r.models != nullptr) {
    measured = load_measured_frames(o.data.db, o.data.perf.empty() ? std::vector<std::string>{}
                                                                    : std::vector<std::string>{o.data.perf},
                                    models, measured_from);
    for (const std::string& m : measured_from) {
      context.measured_frames_from += (context.measured_frames_from.empty() ? "" : " and ") + m;
    }
    for (scene::Subsystem s : scene::kAllSubsystems) {
      best_fit.push_back(validate::best_fit_agreement(o.kb, models, o.models, s, validate::best_fit_grid(s), 3,
                                                      &measured));
    }
  }
  if (!o.compare_kb.empty()) {
    if (r.models == nullptr) {
      throw std::invalid_argument("--compare-kb needs the models (--mode model or both): the grids of scenes are "
                                  "judged on them");
    }
    const std::vector<scene::Subsystem> all(scene::kAllSubsystems.begin(), scene::kAllSubsystems.end());
    comparison.models_file = o.models;
    comparison.replay_steps = report.steps;
    comparison.columns.push_back(
        validate::judge_knowledge_bases(kb_label(o.kb), o.kb, models, o.models, &measured, all));
    comparison.columns.push_back(
        validate::judge_knowledge_bases(kb_label(o.compare_kb), o.compare_kb, models, o.models, &measured, all));
    if (r.mode != validate::Mode::kReal) {
      comparison.columns[0].replay_model_best_fit = report.model_best_fit;
      comparison.columns[1].replay_model_best_fit = report.compare_model_best_fit;
    }
    if (r.mode != validate::Mode::kModel) {
      comparison.columns[0].replay_real_best_fit = report.real_best_fit;
      comparison.columns[1].replay_real_best_fit = report.compare_real_best_fit;
    }
    context.comparison = &comparison;
  }
  if (!o.report.empty()) {
    // The same report `frameplan report` writes, plus the replay (one writer).
    ReportDataOptions data = o.data;
    data.platform = o.platform;
    const ReportData loaded = load_report_data(data, r.models);
    validate::ReportInputs in;
    in.context = context;
    if (loaded.have_measurements && !loaded.measurements.machine.empty()) {
      in.context.machine = loaded.measurements.machine;
    }
    in.context.written_on = this_machine_unless(in.context.machine);
    in.replay = &report;
    in.rules = rules;
    in.models = r.models;
    attach_report_data(loaded, in);
    validate::write_report_folder(in, o.report);
  }
  if (o.json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& s : report.scenarios) {
      for (const auto& st : s.steps) {
        steps.push_back({{"scenario", s.id},
                         {"claim", st.claim},
                         {"reverse", st.reverse},
                         {"expected", st.expected},
                         {"thesis_selection", st.thesis_selection},
                         {"verified", st.thesis_match},
                         {"thesis_applicable", st.thesis_applicable},
                         {"model_selection", st.model.selection},
                         {"real_selection", st.real.selection},
                         {"model_switches", st.model.switches},
                         {"model_oscillations", st.model.oscillations},
                         {"real_switches", st.real.switches},
                         {"real_oscillations", st.real.oscillations},
                         {"model_held_back", st.model.held_back},
                         {"real_held_back", st.real.held_back}});
      }
    }
    std::cout << nlohmann::json{{"steps", report.steps},
                                {"verified", report.verified},
                                {"failed", report.failed},
                                {"not_applicable", report.not_applicable},
                                {"model_best_fit", report.model_best_fit},
                                {"real_best_fit", report.real_best_fit},
                                {"model_agrees", report.model_agrees},
                                {"real_agrees", report.real_agrees},
                                {"oscillations", report.oscillations},
                                {"rule_analysis", rule_json(rules)},
                                {"best_fit", best_fit_json(best_fit)},
                                {"comparison", comparison_json(comparison)},
                                {"drift", r.mode != validate::Mode::kModel ? drift_json(drift) : nlohmann::json()},
                                {"details", steps}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << validate::report_markdown(report, rules, context);
    if (!o.report.empty()) std::cout << "report written to " << o.report << "/index.html\n";
  }
  return report.failed > 0 ? kExitFailed : kExitOk;
}

}  // namespace

void add_validate_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Replay the thesis's transition scenarios through the selector (exit 1 when a "
      "rule does not give the thesis's selection)");
  cmd->add_option("--scenarios", o->scenarios, "Folder of scenario files")->capture_default_str();
  cmd->add_option("--kb", o->kb, "Folder of <subsystem>.fcl knowledge bases")
      ->capture_default_str();
  cmd->add_option("--models", o->models, "Models file for the model mode (default: the one fitted on this machine, else data/models/default.json)");
  cmd->add_option("--compare-kb", o->compare_kb,
                  "A second folder of knowledge bases (e.g. `frameplan tune --out`), replayed on the same frames "
                  "and judged beside --kb in the text, --json and the report");
  cmd->add_option("--mode", o->mode,
                  "Load facts from the models, real runs, or both; live: run each scenario in the live engine")
      ->check(CLI::IsMember({"model", "real", "both", "live"}))
      ->capture_default_str();
  cmd->add_option("--live-frames", o->live_frames, "--mode live: frames per step")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--evaluate-every", o->evaluate_every, "--mode live: frames between the selector's evaluations")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--report", o->report, "Folder for report.md and index.html");
  cmd->add_option("--platform", o->platform, "GL platform for real runs")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_option("--resolution", o->resolution,
                  "Resolution for real runs, WxH (default: the scenarios', 640x360; the "
                  "thesis's is 1920x1080)");
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  add_report_data_options(cmd, o->data);
  cmd->callback([o, &action] { action = [o] { return run_validate(*o); }; });
}

}  // namespace frameplan::cli
