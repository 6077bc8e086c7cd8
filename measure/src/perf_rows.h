// Row writers shared by perf_db.cpp, perf_csv.cpp and benchmark_import.cpp: each inserts
// inside the caller's transaction and throws DbError naming the database file.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <span>
#include <string>

#include "frameplan/measure/perf_db.h"

namespace frameplan::measure::rows {

std::int64_t insert_configuration(sqlite3* db, const std::string& path, std::int64_t run_id,
                                  const ConfigurationRow& c);
void insert_samples(sqlite3* db, const std::string& path, std::int64_t config_id,
                    std::span<const SampleRow> samples);
// With `skip_existing`, a summary already recorded for (configuration, metric) is left as
// it is (CSV imports are idempotent); otherwise a duplicate is an error. Returns how many
// rows were inserted.
int insert_summaries(sqlite3* db, const std::string& path, std::int64_t config_id,
                     std::span<const SummaryRow> summaries, bool skip_existing = false);
// The configuration's id in the run, or -1.
std::int64_t find_configuration(sqlite3* db, const std::string& path, std::int64_t run_id,
                                const std::string& config_key);

}  // namespace frameplan::measure::rows
