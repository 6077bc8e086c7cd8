// `report --measure` measures only what the report reads (report_plan.h): the report written
// from a shipped dataset cut to the planned configurations is the report written from the
// whole dataset, line for line, but for the line that counts the rows.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "frameplan/measure/perf_db.h"
#include "frameplan/validate/report.h"
#include "frameplan/validate/report_plan.h"

namespace frameplan::validate {
namespace {

const std::string kData = FRAMEPLAN_SOURCE_DIR "/data";

std::vector<measure::FlatSummary> read_csvs(const std::vector<std::string>& paths) {
  measure::PerfDb db = measure::PerfDb::open(":memory:", measure::PerfDb::Mode::kCreate);
  for (const std::string& p : paths) {
    if (std::filesystem::exists(p)) db.import_csv(p);
  }
  return db.summaries();
}

// report.md with the count of rows in its "Measurements:" line left out.
std::string report_without_row_count(const Measurements& m, const model::ModelsFile& models) {
  ReportInputs in;
  in.context.machine = "m";
  in.context.models_file = "models.json";
  in.context.git_revision = "rev";
  in.measurements = &m;
  in.models = &models;
  std::istringstream md(report_markdown(in, report_parts(in)));
  std::string out, line;
  while (std::getline(md, line)) {
    const std::size_t at = line.find(" frame-time summaries;");
    if (at != std::string::npos) line.erase(line.rfind('(', at), at - line.rfind('(', at));
    out += line + "\n";
  }
  return out;
}

class ReportPlan : public ::testing::TestWithParam<std::string> {};

TEST_P(ReportPlan, TheReportFromThePlannedRowsIsTheReportFromAllOfThem) {
  const std::string machine = GetParam();
  const model::ModelsFile models = model::read_models_file(kData + "/models/" + machine + ".json");
  const MeasurementPlan plan = plan_report_measurement(kData + "/sweeps", &models);
  std::set<std::string> planned;
  for (const measure::Sweep& s : plan.sweeps) {
    for (const measure::SweepConfig& c : s.configurations) planned.insert(c.key);
  }
  ASSERT_EQ(static_cast<int>(planned.size()), plan.configurations);
  // A cut, not the whole: the reference sweeps hold far more than the report reads.
  EXPECT_GT(plan.configurations, 100);
  EXPECT_LT(plan.configurations, plan.candidates / 2);

  const std::string dir = kData + "/perf/" + machine;
  const std::vector<measure::FlatSummary> all =
      read_csvs({dir + "/reference.csv", dir + "/shadow_map_size.csv"});
  std::vector<measure::FlatSummary> cut;
  std::set<std::string> found;
  for (const measure::FlatSummary& f : all) {
    if (planned.count(f.configuration.config_key) == 0) continue;
    cut.push_back(f);
    found.insert(f.configuration.config_key);
  }
  // The dataset was measured from the same sweeps: (nearly) every planned row is in it, so
  // the comparison below is of two full reports, not of two empty ones.
  EXPECT_GE(found.size(), planned.size() * 9 / 10) << found.size() << " of " << planned.size();
  const Measurements whole = Measurements::from_summaries(all);
  const Measurements part = Measurements::from_summaries(cut);
  EXPECT_LT(part.points().size(), whole.points().size() / 2);
  const std::string a = report_without_row_count(whole, models);
  const std::string b = report_without_row_count(part, models);
  EXPECT_EQ(a, b);
}

// Only the datasets measured from the sweeps as they are now: rows of a sweep since changed
// can make another scene the reference one, and the plan follows today's sweeps.
INSTANTIATE_TEST_SUITE_P(ShippedDatasets, ReportPlan, ::testing::Values("6aec72d885c7b916"));

}  // namespace
}  // namespace frameplan::validate
