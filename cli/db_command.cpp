// frameplan db ...: the performance database's housekeeping: merge shards, export and
// import the comma-delimited summaries, import Google Benchmark JSON, describe a file.
#include <algorithm>
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/measure/perf_db.h"
#include "frameplan_version.h"

namespace frameplan::cli {
namespace {

using measure::PerfDb;

struct DbOptions {
  std::vector<std::string> inputs;
  std::string out;
  std::string db;
  std::string csv;
  std::string benchmark_json;
  bool json = false;
};

int run_merge(const DbOptions& o) {
  const measure::MergeReport r = measure::merge_databases(o.inputs, o.out);
  if (o.json) {
    std::cout << nlohmann::json{{"out", o.out},
                                {"configurations_added", r.configurations_added},
                                {"configurations_skipped", r.configurations_skipped}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << o.out << ": " << r.configurations_added << " configurations merged from "
              << o.inputs.size() << " files, " << r.configurations_skipped
              << " duplicates skipped\n";
  }
  return kExitOk;
}

int run_export(const DbOptions& o) {
  const PerfDb db = PerfDb::open(o.db, PerfDb::Mode::kReadOnly);
  db.export_csv(o.csv);
  std::cerr << o.csv << ": " << db.summaries().size() << " summaries\n";
  return kExitOk;
}

int run_import(const DbOptions& o) {
  PerfDb db = PerfDb::open(o.db, PerfDb::Mode::kCreate);
  int n = 0;
  if (!o.csv.empty()) n += db.import_csv(o.csv);
  if (!o.benchmark_json.empty())
    n += db.import_benchmark_json(o.benchmark_json, FRAMEPLAN_GIT_REVISION);
  std::cerr << o.db << ": " << n << " rows imported\n";
  return kExitOk;
}

int run_info(const DbOptions& o) {
  const PerfDb db = PerfDb::open(o.db, PerfDb::Mode::kReadOnly);
  const auto rows = db.summaries();
  int noisy = 0;
  std::vector<std::string> machines;  // keys, in the order they first appear
  for (const auto& r : rows) {
    noisy += r.summary.noisy ? 1 : 0;
    if (std::find(machines.begin(), machines.end(), r.machine_key) == machines.end()) {
      machines.push_back(r.machine_key);
    }
  }
  if (o.json) {
    std::cout << nlohmann::json{{"file", o.db},
                                {"schema_version", db.schema_version()},
                                {"configurations", db.count_configurations()},
                                {"samples", db.count_samples()},
                                {"summaries", rows.size()},
                                {"noisy_summaries", noisy},
                                {"machines", machines}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << o.db << ": schema " << db.schema_version() << ", " << db.count_configurations()
              << " configurations, " << db.count_samples() << " samples, " << rows.size()
              << " summaries (" << noisy << " noisy)";
    for (const std::string& m : machines) std::cout << (m == machines.front() ? "; machines " : ", ") << m;
    std::cout << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_db_command(CLI::App& app, Action& action) {
  CLI::App* db = app.add_subcommand("db", "The performance database: merge, export, import");
  db->require_subcommand(1);
  auto o = std::make_shared<DbOptions>();

  CLI::App* merge = db->add_subcommand("merge", "Merge shard databases into a new one");
  merge->add_option("inputs", o->inputs, "Databases to merge")
      ->required()
      ->check(CLI::ExistingFile);
  merge->add_option("--out", o->out, "The new database (must not exist)")->required();
  merge->add_flag("--json", o->json, "Print one JSON document on stdout");
  merge->callback([o, &action] { action = [o] { return run_merge(*o); }; });

  CLI::App* exp = db->add_subcommand("export", "Write the summaries as comma-delimited text");
  exp->add_option("db", o->db, "Database")->required();
  exp->add_option("--csv", o->csv, "Output CSV file")->required();
  exp->callback([o, &action] { action = [o] { return run_export(*o); }; });

  CLI::App* imp = db->add_subcommand(
      "import", "Import CSV summaries or Google Benchmark JSON (all or nothing per file)");
  imp->add_option("db", o->db, "Database (created when missing)")->required();
  auto* csv = imp->add_option("--csv", o->csv, "CSV file written by `db export`");
  auto* bj = imp->add_option("--benchmark-json", o->benchmark_json,
                             "Google Benchmark JSON (--benchmark_out_format=json)");
  imp->callback([o, &action, csv, bj] {
    if (csv->count() == 0 && bj->count() == 0) {
      throw CLI::RequiredError("--csv or --benchmark-json");
    }
    action = [o] { return run_import(*o); };
  });

  CLI::App* info = db->add_subcommand("info", "Describe a database: schema, counts, noisy rows");
  info->add_option("db", o->db, "Database")->required();
  info->add_flag("--json", o->json, "Print one JSON document on stdout");
  info->callback([o, &action] { action = [o] { return run_info(*o); }; });
}

}  // namespace frameplan::cli
