#include "frameplan/measure/perf_db.h"

#include "frameplan/scene/features.h"

#include <sched.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "perf_rows.h"
#include "frameplan/measure/heap.h"
#include "sqlite_util.h"

namespace frameplan::measure {
namespace {

constexpr std::int32_t kApplicationId = 0x46504442;  // "FPDB"

// Schema migrations: entry i takes user_version i to i + 1.
constexpr std::array<const char*, PerfDb::kSchemaVersion> kMigrations = {
    R"sql(
CREATE TABLE machines(
  id INTEGER PRIMARY KEY,
  machine_key TEXT NOT NULL UNIQUE,
  cpu_model TEXT NOT NULL, cores INTEGER NOT NULL, memory_bytes INTEGER NOT NULL,
  renderer TEXT NOT NULL, mesa_version TEXT NOT NULL,
  lp_num_threads TEXT NOT NULL, core_pinning TEXT NOT NULL);
CREATE TABLE runs(
  id INTEGER PRIMARY KEY,
  run_key TEXT NOT NULL UNIQUE,
  machine_id INTEGER NOT NULL REFERENCES machines(id),
  git_revision TEXT NOT NULL, started_at TEXT NOT NULL, command_line TEXT NOT NULL);
CREATE TABLE configurations(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  config_key TEXT NOT NULL, variant TEXT NOT NULL,
  lights INTEGER NOT NULL, dynamic_lights INTEGER NOT NULL, polygons INTEGER NOT NULL,
  objects INTEGER NOT NULL, particles INTEGER NOT NULL, pixels INTEGER NOT NULL,
  features_json TEXT NOT NULL,
  UNIQUE(run_id, config_key));
CREATE INDEX configurations_by_key ON configurations(config_key);
CREATE TABLE samples(
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  seq INTEGER NOT NULL, frame_ms REAL NOT NULL,
  passes_json TEXT NOT NULL, counters_json TEXT NOT NULL,
  PRIMARY KEY(configuration_id, seq));
CREATE TABLE summaries(
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  metric TEXT NOT NULL, count INTEGER NOT NULL,
  median REAL NOT NULL, mad REAL NOT NULL, min REAL NOT NULL, max REAL NOT NULL,
  ci_low REAL NOT NULL, ci_high REAL NOT NULL, coverage REAL NOT NULL, noisy INTEGER NOT NULL,
  PRIMARY KEY(configuration_id, metric));
)sql",
    // 2: what the C library did with freed memory (measure/heap.h); "" before it was kept.
    R"sql(
ALTER TABLE machines ADD COLUMN heap TEXT NOT NULL DEFAULT '';
)sql",
};

MachineInfo read_machine(sql::Statement& s, int first_col) {
  MachineInfo m;
  m.cpu_model = s.text(first_col);
  m.cores = static_cast<int>(s.int64(first_col + 1));
  m.memory_bytes = s.int64(first_col + 2);
  m.renderer = s.text(first_col + 3);
  m.mesa_version = s.text(first_col + 4);
  m.lp_num_threads = s.text(first_col + 5);
  m.core_pinning = s.text(first_col + 6);
  m.heap = s.text(first_col + 7);
  return m;
}

// A configuration from the columns config_key, variant, lights, dynamic_lights, polygons,
// objects, particles, pixels, features_json starting at `first_col`.
ConfigurationRow read_configuration(sql::Statement& s, int first_col) {
  ConfigurationRow c;
  c.config_key = s.text(first_col);
  c.variant = s.text(first_col + 1);
  c.lights = static_cast<int>(s.int64(first_col + 2));
  c.dynamic_lights = static_cast<int>(s.int64(first_col + 3));
  c.polygons = s.int64(first_col + 4);
  c.objects = static_cast<int>(s.int64(first_col + 5));
  c.particles = static_cast<int>(s.int64(first_col + 6));
  c.pixels = s.int64(first_col + 7);
  c.features_json = s.text(first_col + 8);
  return c;
}

// A summary from the columns metric, count, median, mad, min, max, ci_low, ci_high,
// coverage, noisy starting at `first_col`.
SummaryRow read_summary(sql::Statement& s, int first_col) {
  SummaryRow r;
  r.metric = s.text(first_col);
  r.stats.count = static_cast<std::size_t>(s.int64(first_col + 1));
  r.stats.median = s.real(first_col + 2);
  r.stats.mad = s.real(first_col + 3);
  r.stats.min = s.real(first_col + 4);
  r.stats.max = s.real(first_col + 5);
  r.stats.ci_low = s.real(first_col + 6);
  r.stats.ci_high = s.real(first_col + 7);
  r.stats.coverage = s.real(first_col + 8);
  r.noisy = s.int64(first_col + 9) != 0;
  return r;
}

}  // namespace

std::optional<int> swept_map_size(const ConfigurationRow& configuration) {
  // Most rows have none: look for the key before parsing.
  if (configuration.features_json.find("\"shadow_map_size\"") == std::string::npos) return std::nullopt;
  const nlohmann::json f = nlohmann::json::parse(configuration.features_json, nullptr, false);
  if (!f.is_object() || !f.contains("spec") || !f["spec"].is_object()) return std::nullopt;
  const nlohmann::json& spec = f["spec"];
  const auto it = spec.find("shadow_map_size");
  if (it == spec.end() || !it->is_number_integer()) return std::nullopt;
  return it->get<int>();
}

ConfigurationRow configuration_row(std::string key, std::string variant, const scene::Features& f) {
  ConfigurationRow row;
  row.config_key = std::move(key);
  row.variant = std::move(variant);
  row.lights = f.lights;
  row.dynamic_lights = f.dynamic_lights;
  row.polygons = f.polygons;
  row.objects = f.objects;
  row.particles = f.particles;
  row.pixels = f.pixels;
  return row;
}

PerfDb::PerfDb(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}

PerfDb::~PerfDb() {
  if (db_ != nullptr) sqlite3_close(db_);
}

PerfDb::PerfDb(PerfDb&& other) noexcept : db_(other.db_), path_(std::move(other.path_)) {
  other.db_ = nullptr;
}

PerfDb& PerfDb::operator=(PerfDb&& other) noexcept {
  if (this != &other) {
    if (db_ != nullptr) sqlite3_close(db_);
    db_ = other.db_;
    path_ = std::move(other.path_);
    other.db_ = nullptr;
  }
  return *this;
}

void PerfDb::exec(const char* sql_text) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql_text, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string m = message ? message : "unknown error";
    sqlite3_free(message);
    const int code = sqlite3_errcode(db_);
    if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT) {
      m += " (the file is damaged or not an SQLite database)";
    }
    throw DbError(path_ + ": " + m);
  }
}

PerfDb PerfDb::open(const std::string& path, Mode mode) {
  const bool exists = std::filesystem::exists(path);
  if (!exists && mode != Mode::kCreate) {
    throw DbError(path + ": no such database file");
  }
  int flags = mode == Mode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (mode == Mode::kCreate) flags |= SQLITE_OPEN_CREATE;
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  PerfDb db(raw, path);  // closes on every path out
  if (rc != SQLITE_OK) {
    throw DbError(path + ": cannot open: " + (raw ? sqlite3_errmsg(raw) : "out of memory"));
  }
  sqlite3_busy_timeout(raw, 10000);
  // The first read tells a foreign or damaged file apart.
  std::int64_t app_id = 0, version = 0, tables = 0;
  {
    sql::Statement s(raw, db.path_, "PRAGMA application_id");
    if (s.step()) app_id = s.int64(0);
  }
  {
    sql::Statement s(raw, db.path_, "PRAGMA user_version");
    if (s.step()) version = s.int64(0);
  }
  {
    sql::Statement s(raw, db.path_, "SELECT count(*) FROM sqlite_master");
    if (s.step()) tables = s.int64(0);
  }
  if (tables > 0 && app_id != kApplicationId) {
    throw DbError(path + ": an SQLite database, but not a frameplan performance database");
  }
  if (version > kSchemaVersion) {
    throw DbError(path + ": schema version " + std::to_string(version) +
                  " is newer than this frameplan knows (" + std::to_string(kSchemaVersion) +
                  "); use a newer frameplan");
  }
  if (tables > 0) {
    sql::Statement s(raw, db.path_, "PRAGMA quick_check");
    if (s.step() && s.text(0) != "ok") {
      throw DbError(path + ": the database is damaged: " + s.text(0));
    }
  }
  if (mode == Mode::kReadOnly) {
    if (tables == 0) throw DbError(path + ": an empty file, not a frameplan database");
    if (version < kSchemaVersion) {
      throw DbError(path + ": schema version " + std::to_string(version) +
                    " needs migrating; open it once for writing");
    }
    return db;
  }
  db.exec("PRAGMA journal_mode=WAL");
  db.exec("PRAGMA foreign_keys=ON");
  db.migrate();
  return db;
}

void PerfDb::migrate() {
  const int version = schema_version();
  if (version == kSchemaVersion) return;
  sql::Transaction t(db_, path_);
  for (int v = version; v < kSchemaVersion; ++v) exec(kMigrations[static_cast<std::size_t>(v)]);
  exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
  exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  t.commit();
}

void PerfDb::checkpoint() { exec("PRAGMA wal_checkpoint(TRUNCATE)"); }

int PerfDb::schema_version() const {
  sql::Statement s(db_, path_, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.int64(0)) : 0;
}

std::int64_t PerfDb::add_machine(const MachineInfo& m) {
  const std::string key = m.key();
  {
    sql::Statement find(db_, path_, "SELECT id FROM machines WHERE machine_key = ?");
    find.bind(1, key);
    if (find.step()) return find.int64(0);
  }
  sql::Statement insert(db_, path_,
                        "INSERT INTO machines(machine_key, cpu_model, cores, memory_bytes, "
                        "renderer, mesa_version, lp_num_threads, core_pinning, heap) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, key).bind(2, m.cpu_model).bind(3, m.cores).bind(4, m.memory_bytes);
  insert.bind(5, m.renderer).bind(6, m.mesa_version).bind(7, m.lp_num_threads);
  insert.bind(8, m.core_pinning).bind(9, m.heap).run();
  return sqlite3_last_insert_rowid(db_);
}

std::int64_t PerfDb::add_run(std::int64_t machine_id, const RunInfo& run) {
  {
    sql::Statement find(db_, path_, "SELECT id, machine_id FROM runs WHERE run_key = ?");
    find.bind(1, run.run_key);
    if (find.step()) {
      if (find.int64(1) != machine_id) {
        throw DbError(path_ + ": run " + run.run_key + " is already recorded for another machine");
      }
      return find.int64(0);
    }
  }
  sql::Statement insert(db_, path_,
                        "INSERT INTO runs(run_key, machine_id, git_revision, started_at, "
                        "command_line) VALUES (?, ?, ?, ?, ?)");
  insert.bind(1, run.run_key).bind(2, machine_id).bind(3, run.git_revision);
  insert.bind(4, run.started_at).bind(5, run.command_line).run();
  return sqlite3_last_insert_rowid(db_);
}

namespace rows {

std::int64_t insert_configuration(sqlite3* db, const std::string& path, std::int64_t run_id,
                                  const ConfigurationRow& c) {
  sql::Statement insert(db, path,
                        "INSERT INTO configurations(run_id, config_key, variant, lights, "
                        "dynamic_lights, polygons, objects, particles, pixels, features_json) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.bind(1, run_id).bind(2, c.config_key).bind(3, c.variant).bind(4, c.lights);
  insert.bind(5, c.dynamic_lights).bind(6, c.polygons).bind(7, c.objects).bind(8, c.particles);
  insert.bind(9, c.pixels).bind(10, c.features_json).run();
  return sqlite3_last_insert_rowid(db);
}

void insert_samples(sqlite3* db, const std::string& path, std::int64_t config_id,
                    std::span<const SampleRow> samples) {
  sql::Statement insert(db, path,
                        "INSERT INTO samples(configuration_id, seq, frame_ms, passes_json, "
                        "counters_json) VALUES (?, ?, ?, ?, ?)");
  for (const SampleRow& s : samples) {
    insert.bind(1, config_id).bind(2, s.seq).bind(3, s.frame_ms).bind(4, s.passes_json);
    insert.bind(5, s.counters_json).run();
    insert.reset();
  }
}

int insert_summaries(sqlite3* db, const std::string& path, std::int64_t config_id,
                     std::span<const SummaryRow> summaries, bool skip_existing) {
  sql::Statement insert(db, path,
                        skip_existing
                            ? "INSERT OR IGNORE INTO summaries(configuration_id, metric, count, "
                              "median, mad, min, max, ci_low, ci_high, coverage, noisy) "
                              "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"
                            : "INSERT INTO summaries(configuration_id, metric, count, median, "
                              "mad, min, max, ci_low, ci_high, coverage, noisy) "
                              "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  int inserted = 0;
  for (const SummaryRow& r : summaries) {
    const Summary& s = r.stats;
    insert.bind(1, config_id).bind(2, r.metric).bind(3, static_cast<std::int64_t>(s.count));
    insert.bind(4, s.median).bind(5, s.mad).bind(6, s.min).bind(7, s.max).bind(8, s.ci_low);
    insert.bind(9, s.ci_high).bind(10, s.coverage).bind(11, r.noisy ? 1 : 0).run();
    inserted += sqlite3_changes(db) > 0 ? 1 : 0;
    insert.reset();
  }
  return inserted;
}

std::int64_t find_configuration(sqlite3* db, const std::string& path, std::int64_t run_id,
                                const std::string& config_key) {
  sql::Statement s(db, path, "SELECT id FROM configurations WHERE run_id = ? AND config_key = ?");
  s.bind(1, run_id).bind(2, config_key);
  return s.step() ? s.int64(0) : -1;
}

}  // namespace rows

namespace {

using rows::insert_configuration;
using rows::insert_samples;
using rows::insert_summaries;

bool configuration_exists(sqlite3* db, const std::string& path, std::int64_t run_id,
                          const std::string& config_key) {
  return rows::find_configuration(db, path, run_id, config_key) >= 0;
}

}  // namespace

void PerfDb::record_configuration(std::int64_t run_id, const ConfigurationRow& configuration,
                                  std::span<const SampleRow> samples,
                                  std::span<const SummaryRow> summaries) {
  sql::Transaction t(db_, path_);
  if (configuration_exists(db_, path_, run_id, configuration.config_key)) {
    throw DbError(path_ + ": configuration \"" + configuration.config_key +
                  "\" is already recorded for this run");
  }
  const std::int64_t id = insert_configuration(db_, path_, run_id, configuration);
  insert_samples(db_, path_, id, samples);
  insert_summaries(db_, path_, id, summaries);
  t.commit();
}

bool PerfDb::has_configuration(const std::string& machine_key,
                               const std::string& config_key) const {
  sql::Statement s(db_, path_,
                   "SELECT 1 FROM configurations c JOIN runs r ON c.run_id = r.id "
                   "JOIN machines m ON r.machine_id = m.id "
                   "WHERE m.machine_key = ? AND c.config_key = ? LIMIT 1");
  s.bind(1, machine_key).bind(2, config_key);
  return s.step();
}

std::int64_t PerfDb::count_configurations() const {
  sql::Statement s(db_, path_, "SELECT count(*) FROM configurations");
  return s.step() ? s.int64(0) : 0;
}

std::int64_t PerfDb::count_samples() const {
  sql::Statement s(db_, path_, "SELECT count(*) FROM samples");
  return s.step() ? s.int64(0) : 0;
}

std::vector<FlatSummary> PerfDb::summaries() const {
  sql::Statement s(db_, path_,
                   "SELECT m.cpu_model, m.cores, m.memory_bytes, m.renderer, m.mesa_version, "
                   "m.lp_num_threads, m.core_pinning, m.heap, m.machine_key, "
                   "r.run_key, r.git_revision, r.started_at, r.command_line, "
                   "c.config_key, c.variant, c.lights, c.dynamic_lights, c.polygons, "
                   "c.objects, c.particles, c.pixels, c.features_json, "
                   "s.metric, s.count, s.median, s.mad, s.min, s.max, s.ci_low, s.ci_high, "
                   "s.coverage, s.noisy "
                   "FROM summaries s JOIN configurations c ON s.configuration_id = c.id "
                   "JOIN runs r ON c.run_id = r.id JOIN machines m ON r.machine_id = m.id "
                   "ORDER BY r.id, c.id, s.metric");
  std::vector<FlatSummary> out;
  while (s.step()) {
    FlatSummary f;
    f.machine = read_machine(s, 0);
    f.machine_key = s.text(8);
    f.run = {s.text(9), s.text(10), s.text(11), s.text(12)};
    f.configuration = read_configuration(s, 13);
    f.summary = read_summary(s, 22);
    out.push_back(std::move(f));
  }
  return out;
}

MergeReport PerfDb::merge_from(const PerfDb& other) {
  MergeReport report;
  sql::Transaction t(db_, path_);
  std::map<std::int64_t, std::int64_t> machine_ids;  // other's id -> ours
  {
    sql::Statement s(other.db_, other.path_,
                     "SELECT id, cpu_model, cores, memory_bytes, renderer, mesa_version, "
                     "lp_num_threads, core_pinning, heap FROM machines");
    while (s.step()) machine_ids[s.int64(0)] = add_machine(read_machine(s, 1));
  }
  std::map<std::int64_t, std::int64_t> run_ids;
  {
    sql::Statement s(other.db_, other.path_,
                     "SELECT id, machine_id, run_key, git_revision, started_at, command_line "
                     "FROM runs");
    while (s.step()) {
      run_ids[s.int64(0)] =
          add_run(machine_ids.at(s.int64(1)), {s.text(2), s.text(3), s.text(4), s.text(5)});
    }
  }
  sql::Statement configs(other.db_, other.path_,
                         "SELECT id, run_id, config_key, variant, lights, dynamic_lights, "
                         "polygons, objects, particles, pixels, features_json "
                         "FROM configurations ORDER BY id");
  sql::Statement samples(other.db_, other.path_,
                         "SELECT seq, frame_ms, passes_json, counters_json FROM samples "
                         "WHERE configuration_id = ? ORDER BY seq");
  sql::Statement sums(other.db_, other.path_,
                      "SELECT metric, count, median, mad, min, max, ci_low, ci_high, coverage, "
                      "noisy FROM summaries WHERE configuration_id = ? ORDER BY metric");
  while (configs.step()) {
    const std::int64_t run_id = run_ids.at(configs.int64(1));
    const ConfigurationRow c = read_configuration(configs, 2);
    if (configuration_exists(db_, path_, run_id, c.config_key)) {
      ++report.configurations_skipped;
      continue;
    }
    std::vector<SampleRow> sample_rows;
    samples.reset();
    samples.bind(1, configs.int64(0));
    while (samples.step()) {
      sample_rows.push_back(
          {static_cast<int>(samples.int64(0)), samples.real(1), samples.text(2), samples.text(3)});
    }
    std::vector<SummaryRow> summary_rows;
    sums.reset();
    sums.bind(1, configs.int64(0));
    while (sums.step()) summary_rows.push_back(read_summary(sums, 0));
    const std::int64_t id = insert_configuration(db_, path_, run_id, c);
    insert_samples(db_, path_, id, sample_rows);
    insert_summaries(db_, path_, id, summary_rows);
    ++report.configurations_added;
  }
  t.commit();
  return report;
}

MergeReport merge_databases(std::span<const std::string> inputs, const std::string& out) {
  if (inputs.empty()) throw DbError("merge: no input databases given");
  if (std::filesystem::exists(out)) {
    throw DbError(out + ": already exists; merge writes a new database");
  }
  const std::string tmp = out + ".partial-" + std::to_string(::getpid());
  auto remove_tmp = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::error_code ec;
      std::filesystem::remove(tmp + suffix, ec);
    }
  };
  MergeReport total;
  try {
    {
      PerfDb target = PerfDb::open(tmp, PerfDb::Mode::kCreate);
      for (const std::string& in : inputs) {
        const PerfDb source = PerfDb::open(in, PerfDb::Mode::kReadOnly);
        const MergeReport r = target.merge_from(source);
        total.configurations_added += r.configurations_added;
        total.configurations_skipped += r.configurations_skipped;
      }
      target.checkpoint();
    }
    std::filesystem::rename(tmp, out);
  } catch (...) {
    remove_tmp();
    throw;
  }
  remove_tmp();
  return total;
}

}  // namespace frameplan::measure
