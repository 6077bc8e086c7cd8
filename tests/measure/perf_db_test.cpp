#include "frameplan/measure/perf_db.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace frameplan::measure {
namespace {

namespace fs = std::filesystem;

class PerfDbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("frameplan_db_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  static MachineInfo machine() {
    MachineInfo m;
    m.cpu_model = "Test CPU, with a comma";
    m.cores = 2;
    m.memory_bytes = 24ll << 30;
    m.renderer = "llvmpipe (LLVM 15.0.6, 256 bits)";
    m.mesa_version = "22.3.6";
    m.lp_num_threads = "2";
    m.core_pinning = "0-1";
    return m;
  }

  // A database with `configs` configurations of 5 samples each.
  void fill(PerfDb& db, int configs, const std::string& run_key = "run-a") {
    const auto machine_id = db.add_machine(machine());
    const auto run_id = db.add_run(
        machine_id, {run_key, "abc123", "2026-12-13T00:00:00Z", "frameplan bench --sweep \"x y\""});
    for (int i = 0; i < configs; ++i) {
      ConfigurationRow c;
      c.config_key = "shadows.shadow_map/lights=" + std::to_string(i);
      c.variant = "shadows.shadow_map";
      c.lights = i;
      c.dynamic_lights = i;
      c.polygons = 9664;
      c.objects = 1;
      c.pixels = 640 * 360;
      c.features_json = R"({"mesh":"battleship","note":"a, \"quoted\"\nline"})";
      std::vector<SampleRow> samples;
      std::vector<double> ms;
      for (int k = 0; k < 5; ++k) {
        const double t = 1.0 + 0.1 * i + 0.01 * k + 1e-13;
        samples.push_back({k, t, R"({"ambient":0.2})", R"({"draw_calls":3})"});
        ms.push_back(t);
      }
      const SummaryRow summary{"frame_ms", summarize(ms), i % 2 == 1};
      db.record_configuration(run_id, c, samples, std::span(&summary, 1));
    }
  }

  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  fs::path dir_;
};

TEST_F(PerfDbTest, CreatesVersionedSchemaInWalMode) {
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(db.schema_version(), PerfDb::kSchemaVersion);
  fill(db, 2);
  EXPECT_EQ(db.count_configurations(), 2);
  EXPECT_EQ(db.count_samples(), 10);
  EXPECT_TRUE(fs::exists(path("a.sqlite-wal")));
}

TEST_F(PerfDbTest, SchemaRoundTripThroughReopen) {
  {
    PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    fill(db, 3);
  }
  const PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kReadOnly);
  const auto rows = db.summaries();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].configuration.config_key, "shadows.shadow_map/lights=1");
  EXPECT_EQ(rows[1].machine.cpu_model, "Test CPU, with a comma");
  EXPECT_EQ(rows[1].machine_key, machine().key());
  EXPECT_EQ(rows[1].run.command_line, "frameplan bench --sweep \"x y\"");
  EXPECT_TRUE(rows[1].summary.noisy);
  EXPECT_EQ(rows[1].summary.stats.count, 5u);
  EXPECT_DOUBLE_EQ(rows[1].summary.stats.median, 1.0 + 0.1 + 0.02 + 1e-13);
}

TEST_F(PerfDbTest, AddMachineDedupesByKey) {
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(db.add_machine(machine()), db.add_machine(machine()));
  MachineInfo other = machine();
  other.lp_num_threads = "1";
  EXPECT_NE(db.add_machine(other), db.add_machine(machine()));
}

TEST_F(PerfDbTest, ConfigurationIsRecordedOnce) {
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(db, 1);
  const auto run_id = db.add_run(db.add_machine(machine()), {"run-a", "", "", ""});
  ConfigurationRow c;
  c.config_key = "shadows.shadow_map/lights=0";
  EXPECT_THROW(db.record_configuration(run_id, c, {}, {}), DbError);
  EXPECT_EQ(db.count_configurations(), 1);
  EXPECT_TRUE(db.has_configuration(machine().key(), "shadows.shadow_map/lights=0"));
  EXPECT_FALSE(db.has_configuration(machine().key(), "shadows.shadow_map/lights=9"));
  EXPECT_FALSE(db.has_configuration("other-machine", "shadows.shadow_map/lights=0"));
}

TEST_F(PerfDbTest, CsvRoundTripIsExact) {
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 4);
  a.export_csv(path("a.csv"));
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(b.import_csv(path("a.csv")), 4);
  b.export_csv(path("b.csv"));
  EXPECT_EQ(read(path("a.csv")), read(path("b.csv")));
  // Importing the same file again adds nothing.
  EXPECT_EQ(b.import_csv(path("a.csv")), 0);
  EXPECT_EQ(b.count_configurations(), 4);
}

void expect_import_fails_and_changes_nothing(PerfDb& db, const std::string& csv,
                                             const std::string& fragment) {
  const auto before = db.count_configurations();
  try {
    db.import_csv(csv);
    FAIL() << "import accepted " << csv;
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(csv), std::string::npos) << e.what();
  }
  EXPECT_EQ(db.count_configurations(), before);
}

TEST_F(PerfDbTest, TruncatedCsvIsRejectedWholly) {
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 3);
  a.export_csv(path("a.csv"));
  const std::string text = read(path("a.csv"));
  std::ofstream(path("cut.csv"), std::ios::binary) << text.substr(0, text.size() - 7);
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  expect_import_fails_and_changes_nothing(b, path("cut.csv"), "truncated");
}

TEST_F(PerfDbTest, CsvWithBadNumberNamesLineAndColumn) {
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 3);
  a.export_csv(path("a.csv"));
  std::string text = read(path("a.csv"));
  // Third data row (line 4): replace its median with a word.
  std::istringstream lines(text);
  std::string out, line;
  int n = 0;
  while (std::getline(lines, line)) {
    ++n;
    if (n == 4) {
      const auto pos = line.find(",frame_ms,5,");
      ASSERT_NE(pos, std::string::npos);
      const auto start = pos + std::string(",frame_ms,5,").size();
      line = line.substr(0, start) + "fast" + line.substr(line.find(',', start));
    }
    out += line + "\n";
  }
  std::ofstream(path("bad.csv"), std::ios::binary) << out;
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  expect_import_fails_and_changes_nothing(b, path("bad.csv"), ":4: column median");
}

TEST_F(PerfDbTest, CsvWithWrongHeaderOrFieldCount) {
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  std::ofstream(path("h.csv")) << "a,b,c\n1,2,3\n";
  expect_import_fails_and_changes_nothing(b, path("h.csv"), "header");
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 1);
  a.export_csv(path("a.csv"));
  std::string text = read(path("a.csv"));
  std::ofstream(path("f.csv"), std::ios::binary) << text << "x,y\n";
  expect_import_fails_and_changes_nothing(b, path("f.csv"), ":3: expected 32 fields");
}

// The heap policy (measure/heap.h) is a part of the machine a row was measured on: it
// changes the key when set, survives the database, the CSV and a merge, and files from
// before it (no heap column, schema version 1) still read with the keys they had.
TEST_F(PerfDbTest, HeapPolicyIsPartOfTheMachine) {
  MachineInfo resident = machine();
  resident.heap = "resident";
  EXPECT_NE(resident.key(), machine().key());
  // The key of a machine without it is the one it had before the heap column existed
  // (pinned: the shipped reference CSV's machine key is checked on every import).
  MachineInfo xeon;
  xeon.cpu_model = "Intel(R) Xeon(R) Processor";
  xeon.cores = 2;
  xeon.memory_bytes = 25276018688;
  xeon.renderer = "llvmpipe (LLVM 15.0.6, 256 bits)";
  xeon.mesa_version = "22.3.6";
  xeon.lp_num_threads = "0";
  xeon.core_pinning = "0-1";
  EXPECT_EQ(xeon.key(), "84017e46351272e3");

  {
    PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    const auto run_id = a.add_run(a.add_machine(resident), {"run-r", "abc", "t", "bench"});
    ConfigurationRow c;
    c.config_key = "frame.base/lights=4";
    c.variant = "frame.base";
    const SummaryRow summary{"frame_ms", summarize(std::vector<double>{1.0, 1.1, 1.2}), false};
    a.record_configuration(run_id, c, {}, std::span(&summary, 1));
    a.export_csv(path("a.csv"));
  }
  const std::string text = read(path("a.csv"));
  EXPECT_NE(text.find(",noisy,heap\n"), std::string::npos);
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(b.import_csv(path("a.csv")), 1);
  const auto rows = b.summaries();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].machine.heap, "resident");
  EXPECT_EQ(rows[0].machine_key, resident.key());
  PerfDb merged = PerfDb::open(path("m.sqlite"), PerfDb::Mode::kCreate);
  merged.merge_from(PerfDb::open(path("a.sqlite"), PerfDb::Mode::kReadOnly));
  ASSERT_EQ(merged.summaries().size(), 1u);
  EXPECT_EQ(merged.summaries()[0].machine.heap, "resident");
}

TEST_F(PerfDbTest, CsvFromBeforeTheHeapColumnImportsWithTheDefault) {
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 2);
  a.export_csv(path("a.csv"));
  // Drop the last column (",heap" and each row's empty heap field).
  std::istringstream lines(read(path("a.csv")));
  std::string out, line, record;
  int quotes = 0;
  while (std::getline(lines, line)) {
    record += (record.empty() ? "" : "\n") + line;
    for (char ch : line) quotes += ch == '"';
    if (quotes % 2 != 0) continue;  // a quoted field goes on over the next line
    const std::size_t comma = record.rfind(',');
    ASSERT_NE(comma, std::string::npos);
    out += record.substr(0, comma) + "\n";
    record.clear();
    quotes = 0;
  }
  ASSERT_NE(out.find(",noisy\n"), std::string::npos);
  std::ofstream(path("old.csv"), std::ios::binary) << out;
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(b.import_csv(path("old.csv")), 2);
  EXPECT_EQ(b.summaries()[0].machine.heap, "");
  EXPECT_EQ(b.summaries()[0].machine_key, machine().key());
}

TEST_F(PerfDbTest, VersionOneDatabaseIsMigratedOnceOpenedForWriting) {
  {
    PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    fill(a, 2);
  }
  // Make it a version-1 file: no heap column.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path("a.sqlite").c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "ALTER TABLE machines DROP COLUMN heap; PRAGMA user_version=1;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  try {
    PerfDb::open(path("a.sqlite"), PerfDb::Mode::kReadOnly);
    ADD_FAILURE() << "a version-1 file opened read-only";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 1 needs migrating"), std::string::npos)
        << e.what();
  }
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kReadWrite);
  EXPECT_EQ(db.schema_version(), 2);
  const auto rows = db.summaries();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].machine.heap, "");
  EXPECT_EQ(rows[0].machine_key, machine().key());
  EXPECT_EQ(db.add_machine(machine()), db.add_machine(machine()));
}

TEST_F(PerfDbTest, CsvWhoseMachineKeyDoesNotMatchIsRejected) {
  PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  fill(a, 1);
  a.export_csv(path("a.csv"));
  std::string text = read(path("a.csv"));
  const auto pos = text.find("Test CPU");
  text.replace(pos, 4, "Best");
  std::ofstream(path("k.csv"), std::ios::binary) << text;
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  expect_import_fails_and_changes_nothing(b, path("k.csv"), "machine_key");
}

TEST_F(PerfDbTest, ForeignAndDamagedFilesAreRejected) {
  std::ofstream(path("text.sqlite")) << "this is not a database, just text that is long enough "
                                        "to fill a header page of sixteen bytes or more\n";
  EXPECT_THROW(PerfDb::open(path("text.sqlite"), PerfDb::Mode::kReadWrite), DbError);
  const std::string text_before = read(path("text.sqlite"));

  {
    PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    fill(a, 20);
    a.checkpoint();
  }
  const std::string bytes = read(path("a.sqlite"));
  ASSERT_GT(bytes.size(), 8192u);
  std::ofstream(path("cut.sqlite"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    PerfDb::open(path("cut.sqlite"), PerfDb::Mode::kReadOnly);
    ADD_FAILURE() << "opened a truncated database";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.sqlite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read(path("text.sqlite")), text_before);
  EXPECT_THROW(PerfDb::open(path("missing.sqlite"), PerfDb::Mode::kReadOnly), DbError);
}

TEST_F(PerfDbTest, AnotherApplicationsDatabaseIsRejected) {
  // A valid SQLite file with a table of its own, made by the sqlite3 tool (scripts/setup.sh
  // installs it): its application_id is not frameplan's.
  const std::string cmd = "sqlite3 " + path("other.sqlite") + " 'CREATE TABLE t(x);' 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "sqlite3 command-line tool not installed";
  try {
    PerfDb::open(path("other.sqlite"), PerfDb::Mode::kReadWrite);
    ADD_FAILURE() << "opened a foreign database";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("not a frameplan"), std::string::npos) << e.what();
  }
}

TEST_F(PerfDbTest, MergeCombinesShardsAndSkipsDuplicates) {
  {
    PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    fill(a, 3, "run-a");
    PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
    fill(b, 2, "run-b");
  }
  const std::vector<std::string> inputs = {path("a.sqlite"), path("b.sqlite"), path("a.sqlite")};
  const MergeReport r = merge_databases(inputs, path("c.sqlite"));
  EXPECT_EQ(r.configurations_added, 5);
  EXPECT_EQ(r.configurations_skipped, 3);
  const PerfDb c = PerfDb::open(path("c.sqlite"), PerfDb::Mode::kReadOnly);
  EXPECT_EQ(c.count_configurations(), 5);
  EXPECT_EQ(c.count_samples(), 25);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find("partial"), std::string::npos) << entry.path();
  }
}

TEST_F(PerfDbTest, MergeFailureLeavesNoOutput) {
  {
    PerfDb a = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
    fill(a, 1);
  }
  const std::vector<std::string> inputs = {path("a.sqlite"), path("missing.sqlite")};
  EXPECT_THROW(merge_databases(inputs, path("c.sqlite")), DbError);
  EXPECT_FALSE(fs::exists(path("c.sqlite")));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find("partial"), std::string::npos) << entry.path();
  }
  // An existing output is never overwritten.
  EXPECT_THROW(merge_databases(std::vector<std::string>{path("a.sqlite")}, path("a.sqlite")),
               DbError);
}

TEST_F(PerfDbTest, ImportsGoogleBenchmarkJson) {
  std::ofstream(path("bm.json")) << R"({
    "context": {"date": "2026-12-13T10:00:00+00:00", "host_name": "h", "executable": "./bm",
                "num_cpus": 2, "mhz_per_cpu": 2000, "library_build_type": "release"},
    "benchmarks": [
      {"name": "BM_Fuzzy/1024", "run_name": "BM_Fuzzy/1024", "run_type": "iteration",
       "repetitions": 3, "repetition_index": 0, "iterations": 100, "real_time": 1500,
       "cpu_time": 1400, "time_unit": "ns", "items_per_second": 5.0e8},
      {"name": "BM_Fuzzy/1024", "run_name": "BM_Fuzzy/1024", "run_type": "iteration",
       "repetitions": 3, "repetition_index": 1, "iterations": 100, "real_time": 1700,
       "cpu_time": 1600, "time_unit": "ns"},
      {"name": "BM_Fuzzy/1024", "run_name": "BM_Fuzzy/1024", "run_type": "iteration",
       "repetitions": 3, "repetition_index": 2, "iterations": 100, "real_time": 1600,
       "cpu_time": 1500, "time_unit": "ns"},
      {"name": "BM_Fuzzy/1024_median", "run_name": "BM_Fuzzy/1024", "run_type": "aggregate",
       "aggregate_name": "median", "real_time": 1600, "cpu_time": 1500, "time_unit": "ns"},
      {"name": "BM_Other", "run_type": "iteration", "iterations": 10, "real_time": 2,
       "cpu_time": 2, "time_unit": "ms"}
    ]})";
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(db.import_benchmark_json(path("bm.json"), "rev1"), 2);
  EXPECT_EQ(db.count_samples(), 4);
  const auto rows = db.summaries();
  ASSERT_EQ(rows.size(), 4u);  // cpu_ms and real_ms for each configuration
  const FlatSummary& real = rows[1];
  EXPECT_EQ(real.summary.metric, "real_ms");
  EXPECT_EQ(real.configuration.variant, "BM_Fuzzy");
  EXPECT_DOUBLE_EQ(real.summary.stats.median, 1600e-6);
  EXPECT_EQ(real.run.git_revision, "rev1");
  EXPECT_EQ(real.machine.cores, 2);
  EXPECT_EQ(real.machine.heap, "");  // the benchmark binary's context names none

  // The frame benchmarks (shadows, groupings) keep the heap resident and say so in the
  // context; the importer's own policy does not leak into their rows.
  std::string text = read(path("bm.json"));
  text.replace(text.find("\"num_cpus\""), 0, "\"heap\": \"resident\", ");
  std::ofstream(path("bm_heap.json")) << text;
  PerfDb b = PerfDb::open(path("b.sqlite"), PerfDb::Mode::kCreate);
  EXPECT_EQ(b.import_benchmark_json(path("bm_heap.json"), "rev1"), 2);
  EXPECT_EQ(b.summaries()[0].machine.heap, "resident");
}

TEST_F(PerfDbTest, BenchmarkJsonErrorsNameThePath) {
  std::ofstream(path("bm.json")) << R"({"context": {}, "benchmarks": [
      {"name": "BM_A", "real_time": 1, "cpu_time": 1, "time_unit": "ns"},
      {"name": "BM_B", "real_time": "slow", "cpu_time": 1, "time_unit": "ns"}]})";
  PerfDb db = PerfDb::open(path("a.sqlite"), PerfDb::Mode::kCreate);
  try {
    db.import_benchmark_json(path("bm.json"), "");
    FAIL();
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("benchmarks[1].real_time"), std::string::npos) << e.what();
  }
  EXPECT_EQ(db.count_configurations(), 0);
}

TEST(Machine, ProbeFindsCoresAndMemory) {
  const MachineInfo m = probe_machine();
  EXPECT_GE(m.cores, 1);
  EXPECT_GT(m.memory_bytes, 0);
  EXPECT_FALSE(m.core_pinning.empty());
  EXPECT_EQ(m.key().size(), 16u);
}

}  // namespace
}  // namespace frameplan::measure
