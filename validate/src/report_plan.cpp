#include "frameplan/validate/report_plan.h"

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "frameplan/measure/perf_db.h"
#include "frameplan/measure/sim_harness.h"
#include "frameplan/model/composition.h"
#include "frameplan/scene/features.h"
#include "frameplan/scene/scene_json.h"
#include "frameplan/validate/report.h"

namespace frameplan::validate {
namespace {

// The sweeps the report's rows come from (scripts/measure_reference.sh measures all of them).
constexpr std::array<const char*, 10> kReportSweeps = {
    "reference",   "objects",   "objects_meshes", "objects_offscreen", "objects_wide",
    "objects_hd",  "groupings", "physics",        "particles",         "shadow_map_size"};

// A stand-in row for a configuration not measured yet: its scene's counts and spec as the
// bench records them, its frame time the models' prediction (1 ms where they have none).
measure::FlatSummary stand_in_row(const measure::Sweep& sweep, const measure::SweepConfig& c,
                                  const model::ModelsFile* models) {
  measure::FlatSummary f;
  f.machine_key = "stand-in";
  f.run.run_key = sweep.name;
  const scene::Features features = scene::features(c.spec);
  f.configuration = measure::configuration_row(c.key, c.variant, features);
  f.configuration.features_json = "{\"spec\":" + scene::to_json_text(c.spec) + "}";
  double ms = 1;
  if (models != nullptr) {
    // A simulation sweep times its step alone (sim_harness.h): that part's prediction.
    const model::FramePrediction p = model::predict_frame(*models, c.spec);
    const bool step = measure::is_simulation_subsystem(c.subsystem);
    double predicted = p.unmodelled.empty() ? p.frame_ms : 0.0;
    for (const model::PartPrediction& part : p.parts) {
      if (step && part.variant == c.variant) predicted = part.modelled ? part.cost.frame_ms : 0.0;
    }
    if (std::isfinite(predicted) && predicted > 0) ms = predicted;
  }
  f.summary.stats.median = ms;
  return f;
}

}  // namespace

MeasurementPlan plan_report_measurement(const std::string& sweeps_dir, const model::ModelsFile* models) {
  std::vector<measure::Sweep> sweeps;
  std::vector<measure::FlatSummary> stand_in;
  std::map<std::string, double> stand_in_ms;  // by configuration key: the estimate's times
  for (const char* name : kReportSweeps) {
    sweeps.push_back(measure::load_sweep(sweeps_dir + "/" + name + ".json"));
    const measure::Sweep& s = sweeps.back();
    for (const measure::SweepConfig& c : s.configurations) {
      stand_in.push_back(stand_in_row(s, c, models));
      stand_in_ms.emplace(c.key, stand_in.back().summary.stats.median);
      if (s.accuracy) {
        measure::FlatSummary iou = stand_in.back();
        iou.summary.metric = "shadow_iou";
        iou.summary.stats.median = 0.9;
        stand_in.push_back(std::move(iou));
      }
    }
  }
  const Measurements m = Measurements::from_summaries(stand_in);
  ReportInputs in;
  in.measurements = &m;
  in.models = models;
  const std::set<std::string> read = configurations_read(in);
  MeasurementPlan plan;
  std::set<std::string> seen;
  for (measure::Sweep& s : sweeps) {
    plan.candidates += static_cast<int>(s.configurations.size());
    std::erase_if(s.configurations, [&](const measure::SweepConfig& c) {
      return read.count(c.key) == 0 || !seen.insert(c.key).second;
    });
    double sweep_s = 0;
    for (const measure::SweepConfig& c : s.configurations) {
      const double frames = s.repetition.warmup_frames + s.repetition.min_frames;
      sweep_s += frames * stand_in_ms.at(c.key) / 1000.0 * (s.accuracy ? 2 : 1) + 0.3;
    }
    plan.estimate_s += sweep_s;
    plan.lines.push_back(s.name + ": " + std::to_string(s.configurations.size()) + " configurations, about " +
                         std::to_string(static_cast<int>(std::lround(sweep_s))) + " s");
    plan.configurations += static_cast<int>(s.configurations.size());
  }
  std::erase_if(plan.sweeps = std::move(sweeps), [](const measure::Sweep& s) { return s.configurations.empty(); });
  return plan;
}

}  // namespace frameplan::validate
