// frameplan calibrate --out FILE [--minutes M] [--models SOURCE] [--db DB] [--no-install]
// frameplan calibrate --evaluate SOURCE TARGET.csv [--json]
//
// Moves models to this machine with a few minutes of measurement (model/calibrate.h): the
// configurations of the shipped reference sweeps that best pin the source models' terms
// (an I-optimal design), measured with the frame harness into a database (a killed run
// resumes: the finished configurations are kept), and the source models adapted to them.
// The written file records its source, its calibration rows and this machine, and is
// installed in the user's models folder, where predict, plan, select, validate, report and
// tune find it (default_models.h).
//
// --evaluate needs no measurement: the source models (a models file, or a dataset CSV to
// fit) moved to the machine of a target dataset, for several numbers of calibration rows,
// against three baselines.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "command.h"
#include "default_models.h"
#include "drift_json.h"
#include "frameplan/measure/bench.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan/measure/ruler.h"
#include "frameplan/model/calibrate.h"
#include "frameplan/model/composition.h"
#include "frameplan/model/cross_validation.h"
#include "frameplan_version.h"
#include "llvmpipe_env.h"
#include "report_data.h"

namespace frameplan::cli {
namespace {

struct CalibrateOptions {
  std::string out;
  double minutes = 3;
  int max_configurations = 40;
  std::string models = FRAMEPLAN_DATA_DIR "/models/default.json";
  std::string db;
  bool no_install = false;
  std::string heap;  // "": as the source models' rows were measured
  bool pin_fastest = false;
  std::vector<std::string> evaluate;  // SOURCE TARGET
  std::vector<std::string> score;     // MODELS DATASET
  bool json = false;
  std::string command_line;
};

int run_evaluate(const CalibrateOptions& o) {
  const std::string& source_path = o.evaluate.at(0);
  const std::string& target_path = o.evaluate.at(1);
  model::ModelsFile source;
  if (std::filesystem::path(source_path).extension() == ".json") {
    source = model::read_models_file(source_path);
  } else {
    std::cerr << "fitting " << source_path << " (the source machine's models)\n";
    source = model::fit_models(read_dataset(source_path), source_path);
  }
  const std::vector<measure::FlatSummary> target = read_dataset(target_path);
  const std::vector<int> ks = {5, 10, 20, 40, 80, 120, 200};
  const std::vector<model::TransferPoint> points = model::evaluate_transfer(source, target, ks, true);
  if (o.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const model::TransferPoint& t : points) {
      rows.push_back({{"k", t.k},
                      {"predicted_rows", t.predicted_rows},
                      {"method", {{"median", t.method_median}, {"p95", t.method_p95}}},
                      {"unchanged", {{"median", t.unchanged_median}, {"p95", t.unchanged_p95}}},
                      {"global_scale", {{"median", t.global_median}, {"p95", t.global_p95}}},
                      {"fresh_fit", {{"median", t.fresh_median}, {"p95", t.fresh_p95}}}});
    }
    std::cout << nlohmann::json{{"source", source_path}, {"target", target_path}, {"points", rows}}.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "source " << source_path << " -> target " << target_path
            << ": |predicted - measured| / measured over the target's other drawn frames, median / p95\n\n"
            << "| k | rows predicted | calibrated | source unchanged | one global scale | fresh fit on the k |\n"
            << "|---|---|---|---|---|---|\n";
  for (const model::TransferPoint& t : points) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "| %d | %d | %.1f%% / %.1f%% | %.1f%% / %.1f%% | %.1f%% / %.1f%% | %.1f%% / %.1f%% |\n", t.k,
                  t.predicted_rows, 100 * t.method_median, 100 * t.method_p95, 100 * t.unchanged_median,
                  100 * t.unchanged_p95, 100 * t.global_median, 100 * t.global_p95, 100 * t.fresh_median,
                  100 * t.fresh_p95);
    std::cout << line;
  }
  std::cout << "\nThe fresh fit counts a frame it cannot predict (a variant none of the k rows measured) as 100%.\n";
  return kExitOk;
}

// How well a models file predicts a dataset's drawn frames, leaving out the rows it was
// calibrated on (their configurations are named in its calibration lines).
int run_score(const CalibrateOptions& o) {
  const model::ModelsFile models = model::read_models_file(o.score.at(0));
  std::set<std::string> used;
  for (const std::string& line : models.calibration) {
    const std::size_t colon = line.find(": measured ");
    if (colon != std::string::npos) used.insert(line.substr(0, colon));
  }
  const std::vector<model::CalibrationRow> rows = model::calibration_rows(read_dataset(o.score.at(1)));
  const model::Contributions c = model::contributions(models, rows);
  std::vector<double> errors;
  int left_out = 0, unpredictable = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (used.count(rows[i].config_key) != 0) {
      ++left_out;
      continue;
    }
    if (!c.predictable[i]) {
      ++unpredictable;
      continue;
    }
    errors.push_back(std::abs(c.predicted[i] - rows[i].measured_ms) / rows[i].measured_ms);
  }
  const auto q = [&](double p) { return errors.empty() ? 0.0 : model::quantile(errors, p); };
  if (o.json) {
    std::cout << nlohmann::json{{"models", o.score[0]}, {"dataset", o.score[1]}, {"rows", errors.size()},
                                {"left_out_calibration_rows", left_out}, {"unpredictable", unpredictable},
                                {"median", q(0.5)}, {"p95", q(0.95)}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("%s on %s: %zu drawn frames, median %.1f%%, p95 %.1f%% (%d calibration rows left out, %d without a "
                "model)\n",
                o.score[0].c_str(), o.score[1].c_str(), errors.size(), 100 * q(0.5), 100 * q(0.95), left_out,
                unpredictable);
  }
  return kExitOk;
}

// The candidate configurations: the shipped reference sweeps' drawn frames.
std::vector<measure::SweepConfig> candidates() {
  std::vector<measure::SweepConfig> out;
  std::set<std::string> keys;
  for (const char* name : {"reference", "groupings", "objects_meshes"}) {
    const measure::Sweep s = measure::load_sweep(std::string(FRAMEPLAN_DATA_DIR) + "/sweeps/" + name + ".json");
    for (const measure::SweepConfig& c : s.configurations) {
      if (c.variant.rfind("physics.", 0) == 0 || c.variant.rfind("particles.", 0) == 0) continue;
      if (keys.insert(c.key).second) out.push_back(c);
    }
  }
  return out;
}

int run_calibrate(const CalibrateOptions& given) {
  CalibrateOptions o = given;
  if (o.out.empty()) throw std::invalid_argument("calibrate: expected --out FILE (or --evaluate SOURCE TARGET)");
  if (!(o.minutes > 0)) throw std::invalid_argument("--minutes: expected a positive number of minutes");
  if (o.db.empty()) o.db = o.out + ".sqlite";
  const model::ModelsFile source = model::read_models_file(o.models);
  // Measure the way the source's rows were measured: the calibration adapts their costs.
  match_models_llvmpipe_threads(source, std::cerr);
  if (o.heap.empty()) {
    match_models_heap(source, std::cerr);
  } else {
    apply_heap_option(o.heap);
  }
  const char* lp = std::getenv("LP_NUM_THREADS");
  if (o.pin_fastest && (lp == nullptr || std::string(lp) != "0")) {
    throw std::invalid_argument("calibrate: --pin-fastest expects LP_NUM_THREADS=0 (one thread draws the frame)");
  }

  // The design: the candidates that most reduce the prediction variance over all of them,
  // as many as fit the time (each configuration's frames at the source's predicted time,
  // with room for a slower machine, plus its set-up).
  const std::vector<measure::SweepConfig> all = candidates();
  std::vector<model::CalibrationRow> rows;
  for (const measure::SweepConfig& c : all) rows.push_back({c.key, c.variant, c.spec, 0.0});
  const model::Contributions contrib = model::contributions(source, rows);
  const std::vector<int> order = model::choose_design(contrib, o.max_configurations);
  measure::RepetitionPolicy repetition;
  repetition.warmup_frames = 2;
  repetition.min_frames = 6;
  repetition.max_frames = 20;
  repetition.target_relative_ci = 0.03;
  measure::Sweep sweep;
  sweep.name = "calibrate";
  sweep.file = "(frameplan calibrate)";
  sweep.repetition = repetition;
  double estimate_s = 0;
  for (int i : order) {
    const double frames = repetition.warmup_frames + repetition.min_frames;
    const double cost = 1.5 * frames * contrib.predicted[static_cast<std::size_t>(i)] / 1000.0 + 0.5;
    if (!sweep.configurations.empty() && estimate_s + cost > 60.0 * o.minutes) break;
    estimate_s += cost;
    sweep.configurations.push_back(all[static_cast<std::size_t>(i)]);
  }
  std::fprintf(stderr, "calibrate: %zu configurations of %zu candidates, about %.0f s (the design's order; %s)\n",
               sweep.configurations.size(), all.size(), estimate_s, o.db.c_str());
  measure::BenchOptions b;
  b.db_path = o.db;
  b.resume = true;  // a killed calibration goes on where it stopped
  b.git_revision = FRAMEPLAN_GIT_REVISION;
  b.command_line = o.command_line;
  b.harness.pin_fastest_cpu = o.pin_fastest;
  // The rows carry the machine's drift while they were measured: a ruler read before and
  // after them says how much (recorded in the file's calibration lines).
  measure::Drift drift;
  drift.before = measure::read_ruler(b.harness);
  const measure::BenchReport report = measure::run_bench(sweep, b, std::cerr);
  drift.after = measure::read_ruler(b.harness);
  std::cerr << "calibrate: " << drift.line() << "\n";

  // The rows this machine measured for the design.
  std::set<std::string> wanted;
  for (const measure::SweepConfig& c : sweep.configurations) wanted.insert(c.key);
  std::vector<measure::FlatSummary> measured;
  {
    const measure::PerfDb db = measure::PerfDb::open(o.db, measure::PerfDb::Mode::kReadOnly);
    const measure::MachineInfo probe = measure::probe_machine();
    for (measure::FlatSummary& f : db.summaries()) {
      if (wanted.count(f.configuration.config_key) == 0) continue;
      if (f.machine.cpu_model != probe.cpu_model || f.machine.cores != probe.cores) continue;
      measured.push_back(std::move(f));
    }
  }
  std::vector<model::CalibrationRow> cal_rows = model::calibration_rows(measured);
  bool all_noisy = false;
  if (cal_rows.empty() && !measured.empty()) {
    // Every row was flagged noisy: calibrate on them, and say so (a noisy row is still this
    // machine's frame, measured less surely).
    cal_rows = model::calibration_rows(measured, true);
    all_noisy = !cal_rows.empty();
    if (all_noisy) {
      std::cerr << "calibrate: every measured configuration was flagged noisy (the host was busy): calibrating on "
                   "them anyway; rerun on a quieter machine for a surer file\n";
    }
  }
  if (cal_rows.empty()) {
    throw std::runtime_error("calibrate: no configuration was measured (" + std::to_string(report.failed) +
                             " failed): nothing to calibrate on");
  }
  const model::Contributions c = model::contributions(source, cal_rows);
  std::vector<double> ms;
  std::vector<int> idx;
  for (std::size_t i = 0; i < cal_rows.size(); ++i) {
    ms.push_back(cal_rows[i].measured_ms);
    if (c.predictable[i]) idx.push_back(static_cast<int>(i));
  }
  const model::Calibration cal = model::fit_calibration(c, ms, idx);
  std::ostringstream what;
  what << "calibrated from " << o.models << " with " << idx.size() << " configurations measured on this machine ("
       << o.db << ")";
  model::ModelsFile out = model::apply_calibration(source, cal, what.str());
  out.calibrated_from = o.models;
  const measure::FlatSummary& first = measured.front();
  out.machine_key = first.machine_key;
  model::record_machine(out, first.machine);
  out.machine += " (calibrated)";
  out.source_rows = static_cast<int>(idx.size());
  out.created_at = measure::utc_now_iso8601();
  out.git_revision = FRAMEPLAN_GIT_REVISION;
  char line[256];
  std::snprintf(line, sizeof line, "shared scale %.3f; prior sd of each term's log scale %g, %s", cal.shared_scale,
                cal.prior_sd, cal.prior_sd_choice.c_str());
  out.calibration.push_back(line);
  out.calibration.push_back("drift while measuring: " + drift.line());
  if (all_noisy) out.calibration.push_back("every calibration row was flagged noisy: calibrated on them anyway");
  std::vector<double> before, after;
  for (int i : idx) {
    const auto u = static_cast<std::size_t>(i);
    const double calibrated = model::calibrated_ms(c, cal, i);
    std::snprintf(line, sizeof line, "%s: measured %.3f ms, source %.3f ms, calibrated %.3f ms",
                  cal_rows[u].config_key.c_str(), ms[u], c.predicted[u], calibrated);
    out.calibration.push_back(line);
    before.push_back(std::abs(c.predicted[u] - ms[u]) / ms[u]);
    after.push_back(std::abs(calibrated - ms[u]) / ms[u]);
  }
  model::write_models_file(out, o.out);
  std::string installed;
  if (!o.no_install && !user_models_dir().empty()) {
    std::filesystem::create_directories(user_models_dir());
    installed = user_models_dir() + "/" + out.machine_key + "-calibrated.json";
    model::write_models_file(out, installed);
  }
  const auto median = [](const std::vector<double>& v) { return v.empty() ? 0.0 : model::quantile(v, 0.5); };
  if (o.json) {
    std::cout << nlohmann::json{{"out", o.out},
                                {"installed", installed},
                                {"db", o.db},
                                {"source", o.models},
                                {"configurations", idx.size()},
                                {"measured", report.measured},
                                {"resumed", report.skipped},
                                {"failed", report.failed},
                                {"wall_seconds", report.wall_seconds},
                                {"drift", drift_json(drift)},
                                {"shared_scale", cal.shared_scale},
                                {"prior_sd", cal.prior_sd},
                                {"calibration_rows_median_error_before", median(before)},
                                {"calibration_rows_median_error_after", median(after)}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("calibrated %s from %s on %zu configurations (%d measured now, %d kept from before, %.0f s): "
                "shared scale %.3f, the rows' median error %.1f%% before, %.1f%% after\nwrote %s\n",
                out.machine.c_str(), o.models.c_str(), idx.size(), report.measured, report.skipped,
                report.wall_seconds, cal.shared_scale, 100 * median(before), 100 * median(after), o.out.c_str());
    std::printf("%s\n", drift.line().c_str());
    if (!installed.empty()) std::printf("installed %s: this machine's default models from now on\n", installed.c_str());
  }
  return report.failed > 0 ? kExitFailed : kExitOk;
}

}  // namespace

void add_calibrate_command(CLI::App& app, Action& action, const std::string& command_line) {
  auto o = std::make_shared<CalibrateOptions>();
  o->command_line = command_line;
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Adapt another machine's models to this one with a few minutes of measurement (or --evaluate "
                   "the method offline on two datasets)");
  cmd->add_option("--out", o->out, "Models file to write");
  cmd->add_option("--minutes", o->minutes, "Measurement time to spend")->capture_default_str();
  cmd->add_option("--max-configurations", o->max_configurations, "At most this many configurations")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--models", o->models, "The models to adapt")->capture_default_str();
  cmd->add_option("--db", o->db, "Performance database for the measurements (default: OUT.sqlite; rerun to resume)");
  cmd->add_flag("--no-install", o->no_install, "Do not install the result in the user's models folder");
  cmd->add_option("--heap", o->heap,
                  "resident or trim: what the C library does with freed memory while measuring (default: as the "
                  "source models' rows were measured; measure/heap.h)")
      ->check(CLI::IsMember({std::string("resident"), std::string("trim")}));
  cmd->add_flag("--pin-fastest", o->pin_fastest,
                "Pin the drawing thread to the CPU with the fastest host probe before each configuration, as the "
                "reference sweeps were measured (needs LP_NUM_THREADS=0)");
  cmd->add_option("--evaluate", o->evaluate,
                  "SOURCE TARGET: move SOURCE (a models file, or a dataset CSV to fit) to TARGET's machine (a "
                  "dataset CSV or database) for several numbers of calibration rows, against three baselines")
      ->expected(2);
  cmd->add_option("--score", o->score,
                  "MODELS DATASET: the models' error on the dataset's drawn frames (CSV or database), leaving out "
                  "the rows they were calibrated on")
      ->expected(2);
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] {
    action = [o] {
      if (!o->evaluate.empty() && !o->score.empty()) throw std::invalid_argument("--evaluate and --score: give one");
      if (!o->evaluate.empty()) return run_evaluate(*o);
      if (!o->score.empty()) return run_score(*o);
      return run_calibrate(*o);
    };
  });
}

}  // namespace frameplan::cli
