// The report's data options, shared by `frameplan report` and `frameplan validate --report`
// (cli/report_command.cpp): where the measurements come from, the accuracy rows, and the
// screenshots.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/models_file.h"
#include "frameplan/validate/report.h"

namespace CLI {
class App;
}

namespace frameplan::cli {

struct ReportDataOptions {
  std::string db;    // a performance database
  std::string perf;  // or its CSV export; neither: data/perf/<models' machine>/reference.csv
  std::vector<std::string> accuracy;  // `frameplan accuracy --json` outputs
  bool no_accuracy = false;  // neither files nor measuring: the section says how to get it
  bool screenshots = false;
  std::string screenshot_resolution = "320x180";
  std::string platform = "osmesa";
};

// --db, --perf, --accuracy, --no-accuracy, --screenshots, --screenshot-resolution.
// (--platform is the command's own.)
void add_report_data_options(CLI::App* cmd, ReportDataOptions& o);

struct ReportData {
  validate::Measurements measurements;
  bool have_measurements = false;
  std::vector<validate::AccuracySubsystem> accuracy;
  std::string accuracy_note;
  validate::ScreenshotOptions screenshots;
};

// Reads (or measures) what the options name. Throws std::invalid_argument for bad input.
ReportData load_report_data(const ReportDataOptions& o, const model::ModelsFile* models);

// The frames best fit is judged by (validate/best_fit.h): the database and CSV exports
// given, else this machine's shipped ones beside the models (data/perf/<the models'
// machine>/reference.csv and held_out.csv, those that exist). `sources` lists what was read.
validate::MeasuredFrames load_measured_frames(const std::string& db, const std::vector<std::string>& csvs,
                                              const model::ModelsFile& models, std::vector<std::string>& sources);

// The summaries of a performance database, or of its CSV export (a path ending .csv, read
// through an in-memory database, checked as `db import` checks it).
std::vector<measure::FlatSummary> read_dataset(const std::string& path);

// The calibration's transfer evaluation between every two shipped datasets
// (data/perf/<machine>/reference.csv), both ways: the report's section on moving the models.
std::vector<validate::TransferCurve> shipped_transfer_curves(std::ostream& log);

// Fills the inputs' measurement, accuracy and screenshot fields from `data`.
void attach_report_data(const ReportData& data, validate::ReportInputs& inputs);

}  // namespace frameplan::cli
