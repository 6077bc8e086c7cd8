// frameplan report --out DIR [--db D | --perf CSV] [--models M] [--accuracy FILE ... |
//                  --no-accuracy] [--screenshots] [--screenshot-resolution WxH]
//                  [--platform osmesa|egl]
// frameplan report --out DIR --measure [--minutes M] [--db D] ...
// Writes the report (validate/report.h): index.html, report.md, figures/ (gnuplot SVG) and,
// with --screenshots, screenshots/; atomically (DIR.tmp, renamed at the end). The claims,
// tables and figures come from the measurements: the database, the CSV, or by default this
// machine's reference CSV beside the models (data/perf/<machine>/reference.csv).
//
// --measure measures on this machine exactly the configurations the report reads: the
// reference sweeps' configurations, traced through the claims, tables, figures and
// thresholds (validate::configurations_read) on a stand-in dataset of the models'
// predictions, into the database (default OUT.sqlite; rerun to resume), and writes the
// report from those rows.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "command.h"
#include "default_models.h"
#include "frameplan/measure/bench.h"
#include "frameplan/model/calibrate.h"
#include "frameplan/measure/ruler.h"
#include "frameplan/validate/report_plan.h"
#include "frameplan/render/shadows/accuracy.h"
#include "frameplan/render/shadows/factory.h"
#include "frameplan/scene/scene_json.h"
#include "frameplan/sim/accuracy.h"
#include "frameplan_version.h"
#include "llvmpipe_env.h"
#include "report_data.h"

namespace frameplan::cli {
namespace {

// The scene accuracy and screenshots are rendered in (the thesis's room with the battleship).
const std::string kReferenceScene = FRAMEPLAN_DATA_DIR "/scenes/reference_room.json";

void parse_resolution(const std::string& text, int& w, int& h) {
  if (std::sscanf(text.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 16384 ||
      h > 16384) {
    throw std::invalid_argument("--screenshot-resolution \"" + text +
                                "\": expected WxH, 16 to 16384 a side, e.g. 320x180");
  }
}

// Measured in this run, small: shadows at 160x90 with 2 dynamic lights (the map-based
// algorithms also at three map sizes each), physics and particles
// with their default reference runs (sim/accuracy.h).
std::vector<validate::AccuracySubsystem> measure_accuracy(render::PlatformKind platform,
                                                          bool map_size_series) {
  std::vector<validate::AccuracySubsystem> out;
  scene::SceneSpec spec = scene::load_scene_file(kReferenceScene);
  spec.width = 160;
  spec.height = 90;
  spec.dynamic_lights = 2;
  render::AccuracyOptions options;
  options.platform = platform;
  options.check_errors = false;
  options.timed_frames = 10;
  validate::AccuracySubsystem shadows{"shadows", validate::kShadowErrorMeasure,
                                      "frame time (ms)",
                                      "measured in this run (reference_room.json, 160x90, 2 "
                                      "dynamic lights)",
                                      {}, ""};
  for (std::string_view v : render::implemented_shadow_variants()) {
    const render::ShadowAccuracy a = render::measure_shadow_accuracy(spec, v, options);
    shadows.points.push_back({"shadows." + a.variant, 1.0 - a.shadow.iou(), a.frame_ms});
  }
  // What accuracy costs in time per parameter: the map-based algorithms at three map (or
  // table) sizes each, within each one's range (C4's map-size half reads shadow_map's),
  // unless the measurements hold a map-size sweep.
  const std::pair<const char*, std::array<int, 3>> series[] = {
      {"shadow_map", {128, 512, 2048}}, {"chan_durand", {128, 512, 2048}},
      {"mccool", {32, 128, 256}}, {"thakur", {64, 256, 1024}}};
  for (const auto& [variant, sizes] : series) {
    if (!map_size_series) break;
    for (int size : sizes) {
      render::AccuracyOptions sized = options;
      render::set_map_size(variant, size, sized.settings);
      const render::ShadowAccuracy a = render::measure_shadow_accuracy(spec, variant, sized);
      shadows.points.push_back(
          {"shadows." + a.variant, 1.0 - a.shadow.iou(), a.frame_ms, size});
    }
  }
  out.push_back(shadows);
  for (const std::string subsystem : {"physics", "particles"}) {
    const std::vector<sim::AccuracyRow> rows =
        subsystem == "physics" ? sim::physics_accuracy(sim::PhysicsAccuracyOptions{})
                               : sim::particles_accuracy(sim::ParticleAccuracyOptions{});
    validate::AccuracySubsystem s{subsystem, rows.empty() ? "" : rows.front().error_measure,
                                  "time per step (ms)", "measured in this run (sim/accuracy.h "
                                  "defaults)", {}, ""};
    for (const sim::AccuracyRow& r : rows) {
      s.points.push_back({subsystem + ".cpu." + r.level, r.error, 1e3 * r.time_per_step_s});
    }
    out.push_back(s);
  }
  return out;
}

struct ReportOptions {
  std::string out;
  std::string models;  // "": the file fitted on this machine (default_models.h)
  bool models_given = false;
  ReportDataOptions data;
  bool measure = false;
  double minutes = 20;
  bool no_transfer = false;
  std::string command_line;
};

// Measures the plan into `db` (resuming); returns the ruler's drift over the measuring.
measure::Drift measure_for_report(const ReportOptions& o, const validate::MeasurementPlan& plan,
                                  const std::string& db) {
  std::fprintf(stderr,
               "report --measure: %d of the %d configurations of the report's sweeps are read by its claims, "
               "tables, figures and thresholds; about %.0f min at the models' predictions, into %s (rerun to "
               "resume)\n",
               plan.configurations, plan.candidates, plan.estimate_s / 60, db.c_str());
  for (const std::string& line : plan.lines) std::fprintf(stderr, "  %s\n", line.c_str());
  if (plan.estimate_s > 60 * o.minutes) {
    std::fprintf(stderr, "report --measure: the estimate is over --minutes %g; measuring all of it anyway (a "
                 "report of fewer rows would leave claims unjudged)\n", o.minutes);
  }
  int failed = 0;
  measure::Drift drift;
  drift.before = measure::read_ruler({});
  for (const measure::Sweep& s : plan.sweeps) {
    measure::BenchOptions b;
    b.db_path = db;
    b.resume = true;
    b.git_revision = FRAMEPLAN_GIT_REVISION;
    b.command_line = o.command_line;
    std::fprintf(stderr, "report --measure: %s, %zu configurations\n", s.name.c_str(), s.configurations.size());
    failed += measure::run_bench(s, b, std::cerr).failed;
  }
  if (failed > 0) std::fprintf(stderr, "report --measure: %d configurations failed (named above)\n", failed);
  drift.after = measure::read_ruler({});
  std::fprintf(stderr, "report --measure: %s\n", drift.line().c_str());
  return drift;
}

int run_report(const ReportOptions& given) {
  ReportOptions o = given;
  o.models = models_file_or_default(o.models, std::cerr);
  model::ModelsFile models;
  bool have_models = false;
  std::string models_note;
  try {
    models = model::read_models_file(o.models);
    have_models = true;
    match_models_llvmpipe_threads(models, std::cerr);
    match_models_heap(models, std::cerr);
    note_models_machine(models, std::cerr);
  } catch (const std::invalid_argument& e) {
    // The shipped default is optional here (its predicted columns only); a file the user
    // named must be readable.
    if (o.models_given) throw;
    models_note = e.what();
  }
  measure::Drift drift;
  if (o.measure) {
    if (!o.data.perf.empty()) throw std::invalid_argument("--measure and --perf: --measure writes a database (--db)");
    if (!(o.minutes > 0)) throw std::invalid_argument("--minutes: expected a positive number of minutes");
    if (o.data.db.empty()) {
      std::string dir = std::filesystem::path(o.out).lexically_normal().string();
      while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
      o.data.db = dir + ".sqlite";
    }
    drift = measure_for_report(o, validate::plan_report_measurement(std::string(FRAMEPLAN_DATA_DIR) + "/sweeps", have_models ? &models : nullptr), o.data.db);
  }
  const ReportData data = load_report_data(o.data, have_models ? &models : nullptr);
  validate::ReportInputs in;
  in.context.machine = data.have_measurements && !data.measurements.machine.empty()
                           ? data.measurements.machine
                           : (have_models ? models.machine : "this machine");
  in.context.written_on = this_machine_unless(in.context.machine);
  if (o.measure) in.context.drift = drift.line();
  in.context.models_file = have_models ? o.models : "";
  in.context.git_revision = FRAMEPLAN_GIT_REVISION;
  in.models = have_models ? &models : nullptr;
  attach_report_data(data, in);
  if (!o.no_transfer) in.transfer = shipped_transfer_curves(std::cerr);
  if (!models_note.empty()) std::cerr << "frameplan report: models not used: " << models_note << "\n";
  const validate::ReportParts parts = validate::write_report_folder(in, o.out);
  int holds = 0, fails = 0, na = 0;
  for (const validate::ClaimVerdict& c : parts.claims) {
    std::cout << c.id << ": " << validate::verdict_name(c.verdict) << " (" << c.measured << ")\n";
    (c.verdict == validate::Verdict::kHolds ? holds
     : c.verdict == validate::Verdict::kDoesNotHold ? fails
                                                    : na) += 1;
  }
  std::cout << "claims: " << holds << " hold, " << fails << " do not hold, " << na
            << " not measurable here\n";
  std::cout << "report written to " << o.out << "/index.html\n";
  return kExitOk;
}

}  // namespace

void add_report_data_options(CLI::App* cmd, ReportDataOptions& o) {
  auto* db = cmd->add_option("--db", o.db, "Performance database with the measurements");
  cmd->add_option("--perf", o.perf,
                  "CSV export of a performance database (default: "
                  "data/perf/<the models' machine>/reference.csv)")
      ->excludes(db);
  cmd->add_option("--accuracy", o.accuracy,
                  "Output of `frameplan accuracy --json` (one per subsystem; repeatable)");
  cmd->add_flag("--no-accuracy", o.no_accuracy,
                "Leave out accuracy against time (measured in this run by default: shadows at "
                "160x90, physics, particles; about 5 s)");
  cmd->add_flag("--screenshots", o.screenshots,
                "Render each shadow variant's reference scene into screenshots/ for the tables");
  cmd->add_option("--screenshot-resolution", o.screenshot_resolution,
                  "Resolution of the screenshots, WxH")
      ->capture_default_str();
}

ReportData load_report_data(const ReportDataOptions& o, const model::ModelsFile* models) {
  ReportData d;
  std::string csv;  // the CSV the measurements were read from, if any
  if (!o.db.empty()) {
    d.measurements = validate::load_measurements_db(o.db);
    d.have_measurements = true;
  } else if (!o.perf.empty()) {
    csv = o.perf;
    d.measurements = validate::load_measurements_csv(o.perf);
    d.have_measurements = true;
  } else if (models != nullptr && !models->machine_key.empty()) {
    const std::string shipped =
        std::string(FRAMEPLAN_DATA_DIR) + "/perf/" + models->machine_key + "/reference.csv";
    if (std::filesystem::exists(shipped)) {
      csv = shipped;
      d.measurements = validate::load_measurements_csv(shipped);
      d.have_measurements = true;
    }
  }
  const render::PlatformKind platform = *render::parse_platform(o.platform);
  if (o.no_accuracy && !o.accuracy.empty()) {
    throw std::invalid_argument("--no-accuracy and --accuracy: give one or the other");
  }
  // A map-size sweep in the measurements (bench with "accuracy": true) is the shadows'
  // series of what accuracy costs in time per parameter, in place of any other; with
  // measurements from a CSV, also one exported beside it as shadow_map_size.csv (a
  // dataset's series measured apart from its reference rows).
  std::string series_scene;
  std::string series_from = d.measurements.source;
  std::vector<validate::AccuracyPoint> series =
      d.have_measurements ? validate::map_size_series(d.measurements, series_scene)
                          : std::vector<validate::AccuracyPoint>{};
  if (series.empty() && !csv.empty()) {
    const std::filesystem::path beside = std::filesystem::path(csv).parent_path() / "shadow_map_size.csv";
    if (std::filesystem::exists(beside) && !std::filesystem::equivalent(beside, csv)) {
      series = validate::map_size_series(validate::load_measurements_csv(beside.string()), series_scene);
      series_from = beside.string();
    }
  }
  if (!o.accuracy.empty()) {
    for (const std::string& f : o.accuracy) d.accuracy.push_back(validate::read_accuracy_json(f));
  } else if (!o.no_accuracy) {
    d.accuracy = measure_accuracy(platform, series.empty());
  }
  if (!series.empty()) {
    auto shadows = std::find_if(d.accuracy.begin(), d.accuracy.end(),
                                [](const validate::AccuracySubsystem& a) { return a.subsystem == "shadows"; });
    if (shadows == d.accuracy.end()) {
      d.accuracy.push_back({"shadows", validate::kShadowErrorMeasure, "frame time (ms)", series_from, {}, ""});
      shadows = d.accuracy.end() - 1;
    }
    std::erase_if(shadows->points, [](const validate::AccuracyPoint& p) { return p.map_size > 0; });
    shadows->points.insert(shadows->points.end(), series.begin(), series.end());
    shadows->series_source = series_from + " (" + series_scene + ")";
  }
  d.accuracy_note =
      "No accuracy data in this report. Measure it with `frameplan accuracy --scene "
      "data/scenes/reference_room.json --resolution 160x90 --json > shadows.json` (and "
      "`--subsystem physics`, `--subsystem particles`) and pass the files with `--accuracy`, "
      "or leave out `--no-accuracy` to measure it in the report's run.";
  d.screenshots.enabled = o.screenshots;
  parse_resolution(o.screenshot_resolution, d.screenshots.width, d.screenshots.height);
  d.screenshots.platform = platform;
  if (o.screenshots) {
    d.screenshots.scene = scene::load_scene_file(kReferenceScene);
    if (d.have_measurements && !d.measurements.reference().mesh.empty()) {
      d.screenshots.scene.mesh = d.measurements.reference().mesh;
    }
    d.screenshots.scene.dynamic_lights = 2;
  }
  return d;
}

std::vector<measure::FlatSummary> read_dataset(const std::string& path) {
  const bool csv = std::filesystem::path(path).extension() == ".csv";
  measure::PerfDb db = csv ? measure::PerfDb::open(":memory:", measure::PerfDb::Mode::kCreate)
                           : measure::PerfDb::open(path, measure::PerfDb::Mode::kReadOnly);
  if (csv) db.import_csv(path);
  return db.summaries();
}

std::vector<validate::TransferCurve> shipped_transfer_curves(std::ostream& log) {
  struct Dataset {
    std::string key, path, machine;
    std::vector<measure::FlatSummary> rows;
  };
  std::vector<Dataset> sets;
  const std::filesystem::path perf = std::filesystem::path(FRAMEPLAN_DATA_DIR) / "perf";
  std::error_code ec;
  std::vector<std::filesystem::path> dirs;
  for (const auto& e : std::filesystem::directory_iterator(perf, ec)) {
    if (e.is_directory() && std::filesystem::exists(e.path() / "reference.csv")) dirs.push_back(e.path());
  }
  std::sort(dirs.begin(), dirs.end());
  for (const std::filesystem::path& d : dirs) {
    Dataset s;
    s.key = d.filename().string();
    s.path = "data/perf/" + s.key + "/reference.csv";
    s.rows = read_dataset((d / "reference.csv").string());
    if (s.rows.empty()) continue;
    const measure::MachineInfo& m = s.rows.front().machine;
    s.machine = m.cpu_model + ", " + std::to_string(m.cores) + " cores";
    sets.push_back(std::move(s));
  }
  std::vector<validate::TransferCurve> out;
  for (const Dataset& source : sets) {
    if (sets.size() < 2) break;
    // The source machine's shipped models (fitted from these rows), else a fit of them.
    const std::string shipped = std::string(FRAMEPLAN_DATA_DIR) + "/models/" + source.key + ".json";
    model::ModelsFile models;
    if (std::filesystem::exists(shipped)) {
      models = model::read_models_file(shipped);
    } else {
      log << "report: fitting " << source.path << " for the transfer evaluation\n";
      models = model::fit_models(source.rows, source.path);
    }
    for (const Dataset& target : sets) {
      if (&target == &source) continue;
      out.push_back({source.path, target.path, source.machine, target.machine,
                     model::evaluate_transfer(models, target.rows, {5, 10, 20, 40, 80, 120, 200}, false)});
    }
  }
  return out;
}

void attach_report_data(const ReportData& data, validate::ReportInputs& in) {
  in.measurements = data.have_measurements ? &data.measurements : nullptr;
  in.accuracy = data.accuracy;
  in.accuracy_note = data.accuracy_note;
  in.screenshots = data.screenshots;
}

void add_report_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write the report: the thesis's tables 4.2-4.13 with this machine's numbers, its figures "
      "as SVG (gnuplot), and a verdict on each claim C1-C13 (index.html, report.md)");
  cmd->add_option("--out", o->out, "Report folder (written as OUT.tmp, then renamed)")
      ->required();
  cmd->add_option("--models", o->models, "Models file for the tables' predicted columns (default: the one fitted on this machine, else data/models/default.json)")
      ->each([o](const std::string&) { o->models_given = true; });
  add_report_data_options(cmd, o->data);
  cmd->add_flag("--measure", o->measure,
                "Measure on this machine the configurations the report reads, into --db (default OUT.sqlite; "
                "rerun to resume), and report from them");
  cmd->add_option("--minutes", o->minutes, "With --measure: the time it is expected to take (warns when over)")
      ->capture_default_str();
  o->command_line = "frameplan report --measure";
  cmd->add_flag("--no-transfer", o->no_transfer,
                "Leave out moving the models between the shipped datasets' machines (the calibration's "
                "evaluation, computed in this run)");
  cmd->add_option("--platform", o->data.platform, "GL platform for screenshots and accuracy")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
  cmd->callback([o, &action] { action = [o] { return run_report(*o); }; });
}

}  // namespace frameplan::cli
