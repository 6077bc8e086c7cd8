// The report: report.md and index.html in a folder, with figures/ (gnuplot SVG) and, when
// asked, screenshots/. One writer for `frameplan report` (tables, figures, claims) and
// `frameplan validate --report` (the same, plus the replay of the X-* scenarios, the
// crossovers and the rule-base analysis).
//
// Sections, in order: the machine and the data; the claims C1-C13 with their verdicts
// (claims.h); the thesis's Tables 4.2-4.13 (tables.h); the figures (figures.h: Figs
// 4.3-4.15 analogue, frame time against polygons, the closed-loop FPS-over-time of each X-*
// scenario as Figs 5.4-5.16, accuracy against time per subsystem); then, with a replay, the
// scenario steps, the crossovers and the rule-base analysis.
//
// Atomic: everything is written into DIR.tmp (removed first if a previous run left one),
// which replaces DIR by renames at the end; on any error DIR.tmp is removed and DIR is left
// as it was. gnuplot is looked for before anything is written (ToolMissing, figures.h).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "frameplan/model/calibrate.h"
#include "frameplan/model/models_file.h"
#include "frameplan/validate/best_fit.h"
#include "frameplan/validate/claims.h"
#include "frameplan/validate/crossovers.h"
#include "frameplan/validate/figures.h"
#include "frameplan/validate/figures_accuracy.h"
#include "frameplan/validate/replay.h"
#include "frameplan/validate/report_screenshots.h"
#include "frameplan/validate/rule_analysis.h"
#include "frameplan/validate/tables.h"
#include "frameplan/validate/tables_data.h"

namespace frameplan::validate {

struct KbComparison;  // tune.h

struct ReportContext {
  std::string machine;      // description of the machine the numbers come from
  std::string mode;         // "model", "real", "both"; "" without a replay
  std::string models_file;  // where the predictions came from
  std::string git_revision;
  // Where shadow variants overtake each other on this machine (models); may be null.
  const CrossoverTable* crossovers = nullptr;
  std::string crossover_scene;  // what the table was computed for
  // How often each knowledge base selects the best quality that meets the budget on a
  // grid of scenes (best_fit.h); empty: no such section.
  std::vector<BestFitAgreement> best_fit;
  std::string measured_frames_from;  // the measurements best fit was judged on ("": the models alone)
  // Two folders of knowledge bases side by side (validate --compare-kb); may be null.
  const KbComparison* comparison = nullptr;
  // Where the rows were measured on another machine than the one writing the report: this
  // machine's description, and "this machine" in the text reads "the measured machine".
  std::string written_on;
  // The ruler's readings before and after the run's real frames (measure/ruler.h: how far
  // the machine's speed moved while they were measured), one line; "" when nothing was
  // measured.
  std::string drift;
};

// The calibration's transfer evaluation between two machines' datasets
// (model::evaluate_transfer): error against the number of calibration rows.
struct TransferCurve {
  std::string source, target;                  // the datasets
  std::string source_machine, target_machine;  // their machines, one line each
  std::vector<model::TransferPoint> points;
};

struct LiveScenarioRun;  // live.h

struct ReportInputs {
  ReportContext context;
  const ReplayReport* replay = nullptr;  // null: no replay sections (`frameplan report`)
  // The X-* scenarios run in the live engine (validate --mode live); null: no live section.
  const std::vector<LiveScenarioRun>* live = nullptr;
  std::string live_about;  // what the live runs were: frames, evaluations, knowledge bases
  std::vector<RuleAnalysis> rules;
  const Measurements* measurements = nullptr;  // null: tables and claims say so
  const model::ModelsFile* models = nullptr;   // the tables' predicted columns
  std::vector<AccuracySubsystem> accuracy;
  std::string accuracy_note;  // shown when `accuracy` is empty: how to get it
  ScreenshotOptions screenshots;
  std::string gnuplot;  // the executable; "" looks it up (find_gnuplot)
  // Empty: no section on moving the models to another machine.
  std::vector<TransferCurve> transfer;
};

// What the writer computed and drew, for report_markdown().
struct ReportParts {
  std::vector<ClaimVerdict> claims;
  std::vector<ReportTable> tables;
  FigureSet thesis_figures, replay_figures, accuracy_figures, transfer_figures, live_figures;
};

// Computes, draws and writes the whole report into `dir` (see the header comment). Throws
// ToolMissing without gnuplot, std::runtime_error when the folder cannot be written.
ReportParts write_report_folder(const ReportInputs& inputs, const std::string& dir);

// What the writer computes, without drawing or writing anything; `screenshots` (variant ->
// file) as render_screenshots wrote them, empty without.
ReportParts report_parts(const ReportInputs& inputs, const std::map<std::string, std::string>& screenshots = {});

// The configurations whose numbers the report's claims, tables, figures and thresholds
// read from `inputs.measurements` (Measurements::trace_reads): what `report --measure`
// measures. Draws nothing and writes nothing.
std::set<std::string> configurations_read(const ReportInputs& inputs);

// The whole report.md text.
std::string report_markdown(const ReportInputs& inputs, const ReportParts& parts);
// report.md as a page: headings, paragraphs, lists, tables, images and links; with a small
// script that records, on load, how many images failed (body data-images-broken).
std::string markdown_to_html(const std::string& md);

// The replay, crossover and rule-analysis sections alone (what `frameplan validate`
// prints on stdout).
std::string report_markdown(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                            const ReportContext& context);

// The replay report folder without measurements: write_report_folder() with just these.
void write_report(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                  const ReportContext& context, const std::string& dir);

}  // namespace frameplan::validate
