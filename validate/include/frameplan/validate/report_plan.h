// What `frameplan report --measure` measures: the configurations of the reference sweeps
// (data/sweeps/, the ones scripts/measure_reference.sh measures) whose numbers the report's
// claims, tables, figures and thresholds read. Found by tracing (configurations_read,
// report.h) a stand-in dataset: every configuration of those sweeps with the models'
// predicted time (1 ms where they have none), so the plan needs no measurement and follows
// whatever the report's readers come to read.
#pragma once

#include <string>
#include <vector>

#include "frameplan/measure/sweep.h"
#include "frameplan/model/models_file.h"

namespace frameplan::validate {

// The report's sweeps, each cut to the configurations the report reads (a configuration in
// two sweeps is kept in the first); sweeps left empty are dropped.
struct MeasurementPlan {
  std::vector<measure::Sweep> sweeps;
  int configurations = 0;
  int candidates = 0;
  double estimate_s = 0;  // at the models' predicted times
  std::vector<std::string> lines;  // per sweep, one line each
};

// `sweeps_dir` holds the sweep files; `models` (may be null) gives the stand-in times and
// the tables' predicted columns. Throws scene::SpecError for a sweep file it cannot read.
MeasurementPlan plan_report_measurement(const std::string& sweeps_dir, const model::ModelsFile* models);

}  // namespace frameplan::validate
