// The validation report: report.md and index.html in a folder, from a replay.
#pragma once

#include <string>
#include <vector>

#include "frameplan/validate/crossovers.h"
#include "frameplan/validate/replay.h"
#include "frameplan/validate/rule_analysis.h"

namespace frameplan::validate {

struct ReportContext {
  std::string machine;      // description of the machine the numbers come from
  std::string mode;         // "model", "real", "both"
  std::string models_file;  // where the predictions came from
  std::string git_revision;
  // Where shadow variants overtake each other on this machine (models); may be null.
  const CrossoverTable* crossovers = nullptr;
  std::string crossover_scene;  // what the table was computed for
};

// Writes DIR/report.md and DIR/index.html (creating DIR), each through a temporary file
// renamed at the end. Throws std::runtime_error when the folder cannot be written.
void write_report(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                  const ReportContext& context, const std::string& dir);

// The Markdown text write_report() puts in report.md.
std::string report_markdown(const ReplayReport& report, const std::vector<RuleAnalysis>& rules,
                            const ReportContext& context);

}  // namespace frameplan::validate
