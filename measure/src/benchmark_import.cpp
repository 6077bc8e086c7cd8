// Imports Google Benchmark JSON (--benchmark_out_format=json) into the performance
// database: the file's context becomes the machine and the run, each benchmark name a
// configuration, each repetition a sample, with a summary computed by summarize().
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "frameplan/measure/perf_db.h"
#include "perf_rows.h"
#include "sqlite_util.h"

namespace frameplan::measure {
namespace {

using Json = nlohmann::json;

double to_ms(double value, const std::string& unit, const std::string& where) {
  if (unit == "ns") return value * 1e-6;
  if (unit == "us") return value * 1e-3;
  if (unit == "ms") return value;
  if (unit == "s") return value * 1e3;
  throw DbError(where + ": expected time_unit ns, us, ms or s, got \"" + unit + "\"");
}

// Fields Google Benchmark itself writes; everything else on an entry is a user counter.
bool is_standard_field(const std::string& key) {
  static const char* const kStandard[] = {"name",
                                          "family_index",
                                          "per_family_instance_index",
                                          "run_name",
                                          "run_type",
                                          "repetitions",
                                          "repetition_index",
                                          "threads",
                                          "iterations",
                                          "real_time",
                                          "cpu_time",
                                          "time_unit",
                                          "aggregate_name",
                                          "aggregate_unit",
                                          "error_occurred",
                                          "error_message",
                                          "label"};
  for (const char* s : kStandard) {
    if (key == s) return true;
  }
  return false;
}

struct Pending {
  std::string variant;
  std::vector<SampleRow> samples;
  std::vector<double> cpu_ms;
};

}  // namespace

int PerfDb::import_benchmark_json(const std::string& json_path, const std::string& git_revision) {
  std::ifstream in(json_path, std::ios::binary);
  if (!in) throw DbError(json_path + ": cannot open the benchmark JSON for reading");
  Json doc;
  try {
    doc = Json::parse(in);
  } catch (const Json::exception& e) {
    throw DbError(json_path + ": not valid JSON: " + e.what());
  }
  auto field = [&](const Json& obj, const char* key, const std::string& path) -> const Json& {
    if (!obj.is_object() || !obj.contains(key)) {
      throw DbError(json_path + ": " + path + ": expected a key \"" + key + "\"");
    }
    return obj[key];
  };
  const Json& context = field(doc, "context", "");
  const Json& benchmarks = field(doc, "benchmarks", "");
  if (!benchmarks.is_array()) throw DbError(json_path + ": benchmarks: expected an array");

  MachineInfo m = probe_machine();
  m.heap.clear();  // the benchmark binary's, not this process's: "" unless its context says
  // The file's own description wins over this machine's where it has one.
  if (context.contains("cpu_model") && context["cpu_model"].is_string()) {
    m.cpu_model = context["cpu_model"].get<std::string>();
  }
  if (context.contains("num_cpus") && context["num_cpus"].is_number_integer()) {
    m.cores = context["num_cpus"].get<int>();
  }
  for (const char* key : {"renderer", "mesa_version", "lp_num_threads", "core_pinning", "heap"}) {
    if (context.contains(key) && context[key].is_string()) {
      const std::string v = context[key].get<std::string>();
      if (std::string(key) == "renderer") m.renderer = v;
      if (std::string(key) == "mesa_version") m.mesa_version = v;
      if (std::string(key) == "lp_num_threads") m.lp_num_threads = v;
      if (std::string(key) == "core_pinning") m.core_pinning = v;
      if (std::string(key) == "heap") m.heap = v;
    }
  }

  std::map<std::string, Pending> by_name;
  std::vector<std::string> order;
  for (std::size_t i = 0; i < benchmarks.size(); ++i) {
    const std::string path = "benchmarks[" + std::to_string(i) + "]";
    const Json& b = benchmarks[i];
    const Json& name = field(b, "name", path);
    if (!name.is_string()) throw DbError(json_path + ": " + path + ".name: expected a string");
    if (b.contains("run_type") && b["run_type"] == "aggregate") continue;
    if (b.contains("error_occurred") && b["error_occurred"] == true) continue;
    const std::string run_name = b.contains("run_name") && b["run_name"].is_string()
                                     ? b["run_name"].get<std::string>()
                                     : name.get<std::string>();
    const Json& real = field(b, "real_time", path);
    const Json& cpu = field(b, "cpu_time", path);
    const Json& unit = field(b, "time_unit", path);
    if (!real.is_number() || !std::isfinite(real.get<double>())) {
      throw DbError(json_path + ": " + path + ".real_time: expected a finite number");
    }
    if (!cpu.is_number() || !std::isfinite(cpu.get<double>())) {
      throw DbError(json_path + ": " + path + ".cpu_time: expected a finite number");
    }
    if (!unit.is_string()) throw DbError(json_path + ": " + path + ".time_unit: expected a string");
    const std::string where = json_path + ": " + path + ".time_unit";
    Json counters = Json::object();
    for (const auto& [key, value] : b.items()) {
      if (!is_standard_field(key) && value.is_number()) counters[key] = value;
    }
    counters["iterations"] = b.value("iterations", 0);
    auto [it, inserted] = by_name.try_emplace(run_name);
    if (inserted) {
      order.push_back(run_name);
      it->second.variant = run_name.substr(0, run_name.find('/'));
    }
    SampleRow s;
    s.seq = static_cast<int>(it->second.samples.size());
    s.frame_ms = to_ms(real.get<double>(), unit.get<std::string>(), where);
    s.counters_json = counters.dump();
    it->second.cpu_ms.push_back(to_ms(cpu.get<double>(), unit.get<std::string>(), where));
    it->second.samples.push_back(std::move(s));
  }

  sql::Transaction t(db_, path_);
  const std::int64_t machine_id = add_machine(m);
  RunInfo run;
  run.run_key = new_run_key();
  run.git_revision = git_revision;
  run.started_at = context.value("date", utc_now_iso8601());
  run.command_line = context.value("executable", std::string("google-benchmark"));
  const std::int64_t run_id = add_run(machine_id, run);
  for (const std::string& name : order) {
    Pending& p = by_name[name];
    std::vector<double> real_ms;
    for (const SampleRow& s : p.samples) real_ms.push_back(s.frame_ms);
    SummaryRow wall{"real_ms", summarize(real_ms), false};
    SummaryRow cpu{"cpu_ms", summarize(p.cpu_ms), false};
    ConfigurationRow c;
    c.config_key = name;
    c.variant = p.variant;
    c.features_json = Json{{"source", "google-benchmark"}, {"context", context}}.dump();
    // Inside this file's one transaction (nested transactions are not allowed).
    const std::int64_t config_id = rows::insert_configuration(db_, path_, run_id, c);
    rows::insert_samples(db_, path_, config_id, p.samples);
    const SummaryRow summaries[] = {wall, cpu};
    rows::insert_summaries(db_, path_, config_id, summaries);
  }
  t.commit();
  return static_cast<int>(order.size());
}

}  // namespace frameplan::measure
