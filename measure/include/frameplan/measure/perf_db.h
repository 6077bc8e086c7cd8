// The performance database: the thesis's file-based store of benchmark results (4.1, F7),
// as one SQLite file in WAL mode.
//
// Tables: machines (what ran it: CPU, cores, memory, GL renderer, Mesa version,
// LP_NUM_THREADS, core pinning, heap policy), runs (git revision, time, command line),
// configurations (a variant and the scene features it ran with), samples (one per frame
// or benchmark repetition: time, per-pass times and counters as JSON) and summaries
// (median, MAD, count, 95% interval per metric). Every row that can travel between files
// carries a text key (machine_key, run_key, config_key), so shards merge without clashes.
//
// Writing is one transaction per configuration (record_configuration): a process
// killed at any moment leaves every finished configuration complete and none half
// written, which is what `frameplan bench --resume` relies on. The schema is versioned
// (PRAGMA user_version) and migrated forward on open; a file that is not a frameplan
// database, or is damaged, gives a DbError naming the file and changes nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "frameplan/measure/stats.h"

struct sqlite3;

namespace frameplan::scene {
struct Features;
}

namespace frameplan::measure {

// Bad or damaged input: a database, CSV or JSON file. The message names the file (and
// line for CSV) and what was expected.
class DbError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct MachineInfo {
  std::string cpu_model;
  int cores = 0;
  std::int64_t memory_bytes = 0;
  std::string renderer;  // GL_RENDERER, empty when nothing was rendered
  std::string mesa_version;
  std::string lp_num_threads;  // the environment's LP_NUM_THREADS, empty when unset
  std::string core_pinning;    // the CPU affinity list, e.g. "0-1"
  // What the C library did with freed memory (measure/heap.h): "" for its default,
  // "resident" when frameplan kept it mapped.
  std::string heap;
  // A stable key over all the fields above, so the same machine dedupes across files
  // (heap joins it only when set, so keys from before it existed stay the same).
  std::string key() const;
};

// Reads this machine's description (from /proc and the environment). `renderer` and
// `mesa_version` are left for the caller that has a GL context.
MachineInfo probe_machine();
// The Mesa version in a GL_VERSION string ("4.5 (Core Profile) Mesa 22.3.6" -> "22.3.6"),
// "" when it names none: the caller with a context fills MachineInfo::mesa_version with it.
std::string mesa_version_of(const std::string& gl_version);

struct RunInfo {
  std::string run_key;  // unique; new_run_key() makes one
  std::string git_revision;
  std::string started_at;  // ISO 8601, UTC
  std::string command_line;
};
std::string new_run_key();
std::string utc_now_iso8601();

struct ConfigurationRow {
  std::string config_key;  // canonical description of the configuration, unique per run
  std::string variant;     // "shadows.shadow_map", "fuzzy.eval", ...
  int lights = 0;
  int dynamic_lights = 0;
  std::int64_t polygons = 0;
  int objects = 0;
  int particles = 0;
  std::int64_t pixels = 0;
  std::string features_json = "{}";  // everything else about it
};

// A row for `key` and `variant` with the scene's counts (lights, polygons, objects,
// particles, pixels) from its features; features_json left for the caller.
ConfigurationRow configuration_row(std::string key, std::string variant, const scene::Features& features);

// The map (or table) size a configuration's spec set for its shadow algorithm
// (scene_spec.h shadow_map_size), nullopt when it ran at the algorithm's own. Such a row is
// a point of an accuracy-against-time series: the cost models, which have no map-size
// term, and the reference tables, which compare algorithms at their defaults, leave it
// out.
std::optional<int> swept_map_size(const ConfigurationRow& configuration);

struct SampleRow {
  int seq = 0;
  double frame_ms = 0;
  std::string passes_json = "{}";
  std::string counters_json = "{}";
};

struct SummaryRow {
  std::string metric = "frame_ms";
  Summary stats;
  bool noisy = false;
};

// One summary with everything that identifies it: the CSV row and the models' input.
struct FlatSummary {
  MachineInfo machine;
  std::string machine_key;
  RunInfo run;
  ConfigurationRow configuration;
  SummaryRow summary;
};

struct MergeReport {
  int configurations_added = 0;
  int configurations_skipped = 0;  // already present (same run and config key)
};

class PerfDb {
 public:
  enum class Mode { kReadOnly, kReadWrite, kCreate };
  static constexpr int kSchemaVersion = 2;

  // kCreate makes the file when missing; kReadWrite and kReadOnly require it. Throws
  // DbError for a missing, foreign, damaged or newer-than-known file.
  static PerfDb open(const std::string& path, Mode mode);
  ~PerfDb();
  PerfDb(PerfDb&&) noexcept;
  PerfDb& operator=(PerfDb&&) noexcept;

  int schema_version() const;
  const std::string& path() const { return path_; }

  std::int64_t add_machine(const MachineInfo& machine);  // returns the existing id if known
  std::int64_t add_run(std::int64_t machine_id, const RunInfo& run);
  // All or nothing, in one transaction. Throws DbError if the configuration key is already
  // recorded for this run.
  void record_configuration(std::int64_t run_id, const ConfigurationRow& configuration,
                            std::span<const SampleRow> samples,
                            std::span<const SummaryRow> summaries);
  // Whether any run on this machine has finished the configuration (for --resume).
  bool has_configuration(const std::string& machine_key, const std::string& config_key) const;

  std::int64_t count_configurations() const;
  std::int64_t count_samples() const;
  std::vector<FlatSummary> summaries() const;  // ordered by run, then configuration

  // The thesis's comma-delimited format: one line per summary with a header.
  // Export writes a temporary file and renames it, so a failed export leaves nothing.
  void export_csv(const std::string& csv_path) const;
  // Imports all rows in one transaction; any bad row (named by file and line) rolls the
  // whole import back. Returns the number of summaries imported.
  int import_csv(const std::string& csv_path);

  // Google Benchmark's JSON (--benchmark_out_format=json): one run per file, one
  // configuration per benchmark (run_name), one sample per repetition, a summary per
  // configuration. Returns the number of configurations imported.
  int import_benchmark_json(const std::string& json_path, const std::string& git_revision);

  // Copies every machine, run, configuration, sample and summary of `other` into this one;
  // configurations already present are skipped.
  MergeReport merge_from(const PerfDb& other);

  // Folds the write-ahead log into the main file (before copying or renaming it).
  void checkpoint();

 private:
  PerfDb(sqlite3* db, std::string path);
  void exec(const char* sql) const;
  void migrate();

  sqlite3* db_ = nullptr;
  std::string path_;
};

// Merges `inputs` into a new database at `out` (which must not exist): written to a
// temporary file and renamed at the end, so a failure leaves no partial output.
MergeReport merge_databases(std::span<const std::string> inputs, const std::string& out);

}  // namespace frameplan::measure
