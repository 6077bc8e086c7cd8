// CSV export and import of the performance database's summaries (the thesis's
// comma-delimited format, F7). RFC 4180 quoting; doubles with 17 significant digits so
// a round trip is exact.
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "frameplan/measure/perf_db.h"
#include "perf_rows.h"
#include "sqlite_util.h"

namespace frameplan::measure {
namespace {

constexpr const char* kColumns[] = {"machine_key",
                                    "cpu_model",
                                    "cores",
                                    "memory_bytes",
                                    "renderer",
                                    "mesa_version",
                                    "lp_num_threads",
                                    "core_pinning",
                                    "run_key",
                                    "git_revision",
                                    "started_at",
                                    "command_line",
                                    "config_key",
                                    "variant",
                                    "lights",
                                    "dynamic_lights",
                                    "polygons",
                                    "objects",
                                    "particles",
                                    "pixels",
                                    "features_json",
                                    "metric",
                                    "count",
                                    "median",
                                    "mad",
                                    "min",
                                    "max",
                                    "ci_low",
                                    "ci_high",
                                    "coverage",
                                    "noisy",
                                    "heap"};
constexpr std::size_t kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);
// Files written before the heap column (MachineInfo::heap) end at "noisy"; their
// machines had the C library's default ("").
constexpr std::size_t kColumnCountWithoutHeap = kColumnCount - 1;

std::string quote(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Reads one CSV record (which may span lines inside quotes). Returns false at the end.
// Throws DbError for an unterminated quote.
bool read_record(std::istream& in, const std::string& file, int& line,
                 std::vector<std::string>& fields) {
  fields.clear();
  if (in.peek() == EOF) return false;
  ++line;
  const int start_line = line;
  std::string field;
  bool quoted = false, field_started = false;
  while (true) {
    const int c = in.get();
    if (c == EOF) {
      if (quoted) {
        throw DbError(file + ":" + std::to_string(start_line) +
                      ": a quoted field is not closed before the end of the file (truncated?)");
      }
      throw DbError(file + ":" + std::to_string(start_line) +
                    ": the last line does not end with a newline (truncated?)");
    }
    if (quoted) {
      if (c == '"') {
        if (in.peek() == '"') {
          in.get();
          field += '"';
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        field += static_cast<char>(c);
      }
      continue;
    }
    if (c == '"' && !field_started) {
      quoted = true;
      field_started = true;
    } else if (c == ',') {
      fields.push_back(field);
      field.clear();
      field_started = false;
    } else if (c == '\n') {
      if (!field.empty() && field.back() == '\r') field.pop_back();
      fields.push_back(field);
      return true;
    } else {
      field += static_cast<char>(c);
      field_started = true;
    }
  }
}

class Row {
 public:
  Row(const std::vector<std::string>& fields, const std::string& file, int line)
      : fields_(fields), file_(file), line_(line) {}
  const std::string& text(std::size_t col) const { return fields_[col]; }
  std::int64_t whole(std::size_t col) const {
    const std::string& t = fields_[col];
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0' || errno != 0) bad(col, "a whole number");
    return v;
  }
  double real(std::size_t col) const {
    const std::string& t = fields_[col];
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !std::isfinite(v)) bad(col, "a finite number");
    return v;
  }
  [[noreturn]] void bad(std::size_t col, const std::string& expected) const {
    throw DbError(file_ + ":" + std::to_string(line_) + ": column " + kColumns[col] +
                  ": expected " + expected + ", got \"" + fields_[col] + "\"");
  }

 private:
  const std::vector<std::string>& fields_;
  const std::string& file_;
  int line_;
};

}  // namespace

void PerfDb::export_csv(const std::string& csv_path) const {
  const std::string tmp = csv_path + ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw DbError(csv_path + ": cannot open for writing");
    for (std::size_t i = 0; i < kColumnCount; ++i) out << (i ? "," : "") << kColumns[i];
    out << "\n";
    for (const FlatSummary& f : summaries()) {
      const MachineInfo& m = f.machine;
      const ConfigurationRow& c = f.configuration;
      const Summary& s = f.summary.stats;
      const std::string fields[kColumnCount] = {f.machine_key,
                                                m.cpu_model,
                                                std::to_string(m.cores),
                                                std::to_string(m.memory_bytes),
                                                m.renderer,
                                                m.mesa_version,
                                                m.lp_num_threads,
                                                m.core_pinning,
                                                f.run.run_key,
                                                f.run.git_revision,
                                                f.run.started_at,
                                                f.run.command_line,
                                                c.config_key,
                                                c.variant,
                                                std::to_string(c.lights),
                                                std::to_string(c.dynamic_lights),
                                                std::to_string(c.polygons),
                                                std::to_string(c.objects),
                                                std::to_string(c.particles),
                                                std::to_string(c.pixels),
                                                c.features_json,
                                                f.summary.metric,
                                                std::to_string(s.count),
                                                number(s.median),
                                                number(s.mad),
                                                number(s.min),
                                                number(s.max),
                                                number(s.ci_low),
                                                number(s.ci_high),
                                                number(s.coverage),
                                                f.summary.noisy ? "1" : "0",
                                                m.heap};
      for (std::size_t i = 0; i < kColumnCount; ++i) out << (i ? "," : "") << quote(fields[i]);
      out << "\n";
    }
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw DbError(csv_path + ": error while writing");
    }
  }
  std::filesystem::rename(tmp, csv_path);
}

int PerfDb::import_csv(const std::string& csv_path) {
  std::ifstream in(csv_path, std::ios::binary);
  if (!in) throw DbError(csv_path + ": cannot open the CSV file for reading");
  int line = 0;
  std::vector<std::string> fields;
  if (!read_record(in, csv_path, line, fields)) throw DbError(csv_path + ": empty CSV file");
  if (fields.size() != kColumnCount && fields.size() != kColumnCountWithoutHeap) {
    throw DbError(csv_path + ":1: expected a header of " + std::to_string(kColumnCount) +
                  " columns (" + std::to_string(kColumnCountWithoutHeap) +
                  " in files from before the heap column), got " + std::to_string(fields.size()));
  }
  const std::size_t columns = fields.size();
  for (std::size_t i = 0; i < columns; ++i) {
    if (fields[i] != kColumns[i]) {
      throw DbError(csv_path + ":1: header column " + std::to_string(i + 1) + ": expected \"" +
                    kColumns[i] + "\", got \"" + fields[i] + "\"");
    }
  }
  sql::Transaction t(db_, path_);
  int imported = 0;
  std::int64_t last_config_id = -1;
  std::string last_run_key, last_config_key;
  while (read_record(in, csv_path, line, fields)) {
    if (fields.size() == 1 && fields[0].empty()) continue;  // blank line
    if (fields.size() != columns) {
      throw DbError(csv_path + ":" + std::to_string(line) + ": expected " +
                    std::to_string(columns) + " fields, got " + std::to_string(fields.size()));
    }
    const Row row(fields, csv_path, line);
    MachineInfo m;
    m.cpu_model = row.text(1);
    m.cores = static_cast<int>(row.whole(2));
    m.memory_bytes = row.whole(3);
    m.renderer = row.text(4);
    m.mesa_version = row.text(5);
    m.lp_num_threads = row.text(6);
    m.core_pinning = row.text(7);
    if (columns == kColumnCount) m.heap = row.text(kColumnCount - 1);
    if (m.key() != row.text(0)) {
      row.bad(0, "the key of the machine described in columns 2-8" +
                     std::string(columns == kColumnCount ? " and 32" : "") + " (" + m.key() + ")");
    }
    const std::int64_t machine_id = add_machine(m);
    const RunInfo run{row.text(8), row.text(9), row.text(10), row.text(11)};
    if (run.run_key.empty()) row.bad(8, "a run key");
    const std::int64_t run_id = add_run(machine_id, run);
    ConfigurationRow c;
    c.config_key = row.text(12);
    if (c.config_key.empty()) row.bad(12, "a configuration key");
    c.variant = row.text(13);
    c.lights = static_cast<int>(row.whole(14));
    c.dynamic_lights = static_cast<int>(row.whole(15));
    c.polygons = row.whole(16);
    c.objects = static_cast<int>(row.whole(17));
    c.particles = static_cast<int>(row.whole(18));
    c.pixels = row.whole(19);
    c.features_json = row.text(20);
    SummaryRow r;
    r.metric = row.text(21);
    if (r.metric.empty()) row.bad(21, "a metric name");
    r.stats.count = static_cast<std::size_t>(row.whole(22));
    r.stats.median = row.real(23);
    r.stats.mad = row.real(24);
    r.stats.min = row.real(25);
    r.stats.max = row.real(26);
    r.stats.ci_low = row.real(27);
    r.stats.ci_high = row.real(28);
    r.stats.coverage = row.real(29);
    const std::int64_t noisy = row.whole(30);
    if (noisy != 0 && noisy != 1) row.bad(30, "0 or 1");
    r.noisy = noisy == 1;

    // Rows of one configuration (one per metric) follow each other.
    std::int64_t config_id = last_config_id;
    if (run.run_key != last_run_key || c.config_key != last_config_key) {
      config_id = rows::find_configuration(db_, path_, run_id, c.config_key);
      if (config_id < 0) config_id = rows::insert_configuration(db_, path_, run_id, c);
    }
    last_run_key = run.run_key;
    last_config_key = c.config_key;
    last_config_id = config_id;
    imported += rows::insert_summaries(db_, path_, config_id, std::span(&r, 1),
                                       /*skip_existing=*/true);
  }
  t.commit();
  return imported;
}

}  // namespace frameplan::measure
