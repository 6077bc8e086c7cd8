// frameplan tune --out DIR [--models M] [--perf CSV | --db DB | --no-measurements]
//                [--kb DIR] [--subsystem S ...] [--scenarios DIR] [--json]
// Writes a knowledge base per subsystem re-tuned to this machine (validate/tune.h) and
// judges it beside the thesis's: best fit on the tuning grid and on a grid held out of the
// tuning, the replay of the scenarios with the models' loads, and the rule analysis. Exit 1
// when a tuned knowledge base has a gap or a monotonicity violation on the analysis grid.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "command.h"
#include "default_models.h"
#include "frameplan/scene/catalog.h"
#include "frameplan/validate/replay.h"
#include "frameplan/validate/scenario.h"
#include "frameplan/validate/tables_data.h"
#include "frameplan/validate/tune.h"
#include "llvmpipe_env.h"
#include "report_data.h"

namespace frameplan::cli {
namespace {

struct TuneCliOptions {
  std::string out;
  std::string kb = FRAMEPLAN_DATA_DIR "/knowledge";
  std::string models;  // "": the file fitted on this machine (default_models.h)
  std::vector<std::string> perf;
  std::string db;
  bool no_measurements = false;
  std::vector<std::string> subsystems;
  std::string scenarios = FRAMEPLAN_DATA_DIR "/scenarios";
  bool json = false;
};

// A folder of its own for judging before anything reaches --out.
std::filesystem::path scratch_folder() {
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    const std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("frameplan-tune-" + std::to_string(rd()));
    if (std::filesystem::create_directory(p)) return p;
  }
  throw std::runtime_error("cannot make a scratch folder in " + std::filesystem::temp_directory_path().string());
}

nlohmann::json agreement_json(const validate::BestFitAgreement& b) {
  nlohmann::json misses = nlohmann::json::array();
  for (const validate::BestFitMiss& m : b.examples) {
    misses.push_back({{"scene", m.scene}, {"selected", m.selected}, {"best", m.best}});
  }
  return {{"scenes", b.scenes},   {"agree", b.agree},         {"share", b.share()},
          {"measured", b.measured}, {"no_rule_fired", b.no_rule_fired}, {"examples", misses}};
}

// A path inside the source tree relative to it ("data/knowledge"), else as given: the
// tuned files name their sources the same way on every checkout.
std::string in_tree(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path root = std::filesystem::weakly_canonical(FRAMEPLAN_DATA_DIR "/..", ec);
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return path;
  const std::filesystem::path rel = p.lexically_relative(root);
  if (rel.empty() || rel.begin()->string() == "..") return path;
  return rel.string();
}

int run_tune(const TuneCliOptions& given) {
  TuneCliOptions o = given;
  if (o.no_measurements && (!o.perf.empty() || !o.db.empty())) {
    throw std::invalid_argument("--no-measurements with --perf or --db: give one or the other");
  }
  std::vector<scene::Subsystem> subsystems;
  for (const std::string& name : o.subsystems) {
    const auto s = scene::parse_subsystem(name);
    if (!s) throw std::invalid_argument("--subsystem \"" + name + "\": expected one of shadows, shading, "
                                        "illumination, reflection, physics, particles, post");
    subsystems.push_back(*s);
  }
  if (subsystems.empty()) subsystems.assign(scene::kAllSubsystems.begin(), scene::kAllSubsystems.end());
  o.models = models_file_or_default(o.models, std::cerr);
  const model::ModelsFile models = model::read_models_file(o.models);
  note_models_machine(models, std::cerr);

  std::vector<std::string> sources;
  const validate::MeasuredFrames measured =
      o.no_measurements ? validate::MeasuredFrames{} : load_measured_frames(o.db, o.perf, models, sources);
  std::string source;
  for (const std::string& s : sources) source += (source.empty() ? "" : " and ") + in_tree(s);
  if (source.empty()) {
    std::cerr << "note: no measurements (--perf or --db): every threshold is the budget line of the models\n";
  } else {
    std::cerr << "measured frames from " << source << "\n";
  }

  validate::TuneOptions t;
  t.thesis_kb_dir = o.kb;
  t.thesis_kb_label = in_tree(o.kb);
  t.models = &models;
  t.models_file = in_tree(o.models);
  t.measured = source.empty() ? nullptr : &measured;
  t.measured_source = source;
  t.subsystems = subsystems;
  const std::vector<validate::TunedKnowledgeBase> tuned = validate::tune(t);

  // Judge in a scratch folder: --out gets the files only when everything was computed.
  const std::filesystem::path scratch = scratch_folder();
  struct Cleanup {
    std::filesystem::path p;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  } cleanup{scratch};
  validate::write_tuned(tuned, scratch.string());

  validate::KbComparison cmp;
  cmp.models_file = o.models;
  cmp.columns.push_back(validate::judge_knowledge_bases("tuned", scratch.string(), models, o.models,
                                                        t.measured, subsystems));
  cmp.columns.push_back(validate::judge_knowledge_bases("thesis", o.kb, models, o.models, t.measured, subsystems));
  // The replay with the models' loads, both knowledge bases on the same frames.
  std::vector<validate::Scenario> scenarios;
  for (const validate::Scenario& sc : validate::load_scenarios(o.scenarios)) {
    const auto s = scene::parse_subsystem(sc.subsystem);
    if (s && std::find(subsystems.begin(), subsystems.end(), *s) != subsystems.end()) scenarios.push_back(sc);
  }
  if (!scenarios.empty()) {
    validate::ReplayOptions r;
    r.mode = validate::Mode::kModel;
    r.kb_dir = scratch.string();
    r.compare_kb_dir = o.kb;
    r.models = &models;
    const validate::ReplayReport rep = validate::replay(scenarios, r);
    cmp.replay_steps = rep.steps;
    cmp.columns[0].replay_model_best_fit = rep.model_best_fit;
    cmp.columns[1].replay_model_best_fit = rep.compare_model_best_fit;
  }

  long long gaps = 0, monotonicity = 0;
  for (const validate::RuleAnalysis& a : cmp.columns[0].rules) gaps += a.gaps, monotonicity += a.monotonicity;
  validate::write_tuned(tuned, o.out);

  if (o.json) {
    nlohmann::json subs = nlohmann::json::array();
    for (std::size_t i = 0; i < tuned.size(); ++i) {
      nlohmann::json levels = nlohmann::json::array();
      for (const validate::LevelThreshold& l : tuned[i].levels) {
        levels.push_back({{"term", l.term},
                          {"threshold", l.threshold},
                          {"measured", l.measured},
                          {"measured_fit", l.measured_fit},
                          {"misjudged_at_budget_line", l.wrong_at_budget},
                          {"misjudged_at_threshold", l.wrong_at_threshold},
                          {"best_fit_on_tuning_grid", l.best_fit_where}});
      }
      const auto& ta = cmp.columns[0].rules[i];
      const auto& th = cmp.columns[1].rules[i];
      subs.push_back({{"subsystem", tuned[i].subsystem},
                      {"file", (std::filesystem::path(o.out) / (tuned[i].subsystem + ".fcl")).string()},
                      {"levels", levels},
                      {"tuned", {{"tuning_grid", agreement_json(cmp.columns[0].grid[i])},
                                 {"held_out_grid", agreement_json(cmp.columns[0].held_out[i])},
                                 {"gaps", ta.gaps}, {"conflicts", ta.conflicts}, {"monotonicity", ta.monotonicity},
                                 {"grid_points", ta.points}}},
                      {"thesis", {{"tuning_grid", agreement_json(cmp.columns[1].grid[i])},
                                  {"held_out_grid", agreement_json(cmp.columns[1].held_out[i])},
                                  {"gaps", th.gaps}, {"conflicts", th.conflicts}, {"monotonicity", th.monotonicity},
                                  {"grid_points", th.points}}}});
    }
    std::cout << nlohmann::json{{"out", o.out},
                                {"models", o.models},
                                {"measurements", source},
                                {"replay_steps", cmp.replay_steps},
                                {"replay_best_fit", {{"tuned", cmp.columns[0].replay_model_best_fit},
                                                     {"thesis", cmp.columns[1].replay_model_best_fit}}},
                                {"subsystems", subs}}
                     .dump(2)
              << "\n";
  } else {
    for (const validate::TunedKnowledgeBase& kb : tuned) {
      std::cout << kb.subsystem << ":";
      for (const validate::LevelThreshold& l : kb.levels) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " %s fits below %.3f", l.term.c_str(), l.threshold);
        std::cout << buf << (l.measured > 0 ? " (" + std::to_string(l.measured) + " measured)" : "") << ";";
      }
      std::cout << "\n";
    }
    std::cout << "\n" << validate::comparison_markdown(cmp) << "\nwrote " << tuned.size() << " knowledge bases to "
              << o.out << "\n";
  }
  if (gaps > 0 || monotonicity > 0) {
    std::cerr << "error: the tuned knowledge bases have " << gaps << " gaps and " << monotonicity
              << " monotonicity violations on the analysis grid\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

validate::MeasuredFrames load_measured_frames(const std::string& db, const std::vector<std::string>& csvs,
                                              const model::ModelsFile& models, std::vector<std::string>& sources) {
  validate::MeasuredFrames out;
  if (!db.empty()) {
    out.add(validate::load_measurements_db(db));
    sources.push_back(db);
  }
  for (const std::string& csv : csvs) {
    out.add(validate::load_measurements_csv(csv));
    sources.push_back(csv);
  }
  if (db.empty() && csvs.empty() && !models.machine_key.empty()) {
    for (const char* name : {"reference.csv", "held_out.csv"}) {
      const std::string shipped = std::string(FRAMEPLAN_DATA_DIR) + "/perf/" + models.machine_key + "/" + name;
      if (!std::filesystem::exists(shipped)) continue;
      out.add(validate::load_measurements_csv(shipped));
      sources.push_back(shipped);
    }
  }
  return out;
}

void add_tune_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<TuneCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Write knowledge bases re-tuned to this machine's models and measurements, judged beside the thesis's");
  cmd->add_option("--out", o->out, "Folder for the tuned <subsystem>.fcl files (created when missing)")->required();
  cmd->add_option("--kb", o->kb, "The thesis's knowledge bases: output terms and the comparison")
      ->capture_default_str();
  cmd->add_option("--models", o->models, "Models file (default: the one fitted on this machine, else data/models/default.json)");
  cmd->add_option("--perf", o->perf,
                  "Measurements as CSV exports (repeatable; default: data/perf/<the models' machine>/"
                  "reference.csv and held_out.csv)");
  cmd->add_option("--db", o->db, "Measurements as a performance database");
  cmd->add_flag("--no-measurements", o->no_measurements, "Thresholds from the models alone (the budget line)");
  cmd->add_option("--subsystem", o->subsystems, "Only these subsystems (repeatable; default all)");
  cmd->add_option("--scenarios", o->scenarios, "Scenario folder for the replay")->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] { action = [o] { return run_tune(*o); }; });
}

}  // namespace frameplan::cli
