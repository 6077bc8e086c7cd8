// frameplan bench --sweep SWEEP.json --db FILE.sqlite [--resume] [--shard i/n] [--quick]
// frameplan bench --timeline TIMELINE.json --db FILE.sqlite [--time-passes] [--json]
// Runs a sweep through the frame harness, or a scripted timeline (measure/timeline.h)
// frame by frame, into the performance database.
#include <sched.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "frameplan/measure/bench.h"
#include "frameplan/measure/heap.h"
#include "llvmpipe_env.h"
#include "frameplan_version.h"
#include "timeline_command.h"

namespace frameplan::cli {
namespace {

struct BenchCliOptions {
  std::string sweep, db, shard = "0/1", platform = "osmesa", command_line, pin;
  int lp_threads = -1;  // -1: leave LP_NUM_THREADS as it is
  std::string heap = measure::kHeapResident;  // or "trim": glibc's default
  bool resume = false, quick = false, json = false, pin_fastest = false;
  std::string timeline;
  bool time_passes = false;
};

// "0-1,3" -> CPU set; throws std::invalid_argument naming the bad part.
cpu_set_t parse_cpu_list(const std::string& text) {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    int lo = -1, hi = -1;
    char dash = 0;
    std::istringstream p(part);
    if (!(p >> lo) || lo < 0)
      throw std::invalid_argument("--pin \"" + text + "\": expected CPU numbers like 0-1,3");
    hi = lo;
    if (p >> dash) {
      if (dash != '-' || !(p >> hi) || hi < lo) {
        throw std::invalid_argument("--pin \"" + text + "\": expected CPU numbers like 0-1,3");
      }
    }
    if (hi >= CPU_SETSIZE)
      throw std::invalid_argument("--pin \"" + text + "\": CPU number too large");
    for (int c = lo; c <= hi; ++c) CPU_SET(c, &set);
  }
  if (CPU_COUNT(&set) == 0) throw std::invalid_argument("--pin \"" + text + "\": no CPU named");
  return set;
}

// docs/design.md decision 2: split the cores between the "GPU" (llvmpipe's rasterizer threads)
// and the rest, before the first GL context exists; the machine row records both.
void apply_core_split(const BenchCliOptions& o) {
  apply_heap_option(o.heap);
  if (o.lp_threads >= 0) setenv("LP_NUM_THREADS", std::to_string(o.lp_threads).c_str(), 1);
  if (!o.pin.empty()) {
    const cpu_set_t set = parse_cpu_list(o.pin);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      throw std::invalid_argument("--pin \"" + o.pin + "\": this machine refuses that CPU set");
    }
  }
}

int run_bench_command(const BenchCliOptions& o) {
  apply_core_split(o);
  if (!o.timeline.empty()) {
    if (o.resume || o.quick || o.shard != "0/1") {
      throw std::invalid_argument("bench --timeline: --resume, --quick and --shard are for sweeps");
    }
    return run_timeline_bench_command({o.timeline, o.db, o.platform, o.command_line, o.time_passes, o.json});
  }
  if (o.sweep.empty()) throw std::invalid_argument("bench: expected --sweep SWEEP.json or --timeline TIMELINE.json");
  if (o.time_passes) throw std::invalid_argument("bench: --time-passes is for --timeline (sweeps time frames only)");
  if (o.pin_fastest && o.lp_threads != 0) {
    throw std::invalid_argument("bench: --pin-fastest expects --lp-threads 0 (one thread draws the "
                                "frame; with rasterizer threads the frame runs on every CPU)");
  }
  const measure::Sweep sweep = measure::load_sweep(o.sweep, o.quick);
  measure::check_sweep(sweep);
  measure::BenchOptions b;
  b.db_path = o.db;
  b.resume = o.resume;
  b.shard = measure::parse_shard(o.shard);
  b.harness.platform = *render::parse_platform(o.platform);
  b.harness.pin_fastest_cpu = o.pin_fastest;
  b.git_revision = FRAMEPLAN_GIT_REVISION;
  b.command_line = o.command_line;
  const measure::BenchReport r = measure::run_bench(sweep, b, std::cerr);
  const double noisy_share = r.measured > 0 ? static_cast<double>(r.noisy) / r.measured : 0;
  if (o.json) {
    std::cout << nlohmann::json{{"sweep", sweep.name},
                                {"db", o.db},
                                {"configurations", r.total},
                                {"measured", r.measured},
                                {"skipped", r.skipped},
                                {"failed", r.failed},
                                {"noisy", r.noisy},
                                {"noisy_share", noisy_share},
                                {"wall_seconds", r.wall_seconds}}
                     .dump(2)
              << "\n";
  } else {
    std::cout << sweep.name << ": " << r.total << " configurations, " << r.measured << " measured, "
              << r.skipped << " already done, " << r.failed << " failed, " << r.noisy << " noisy ("
              << 100 * noisy_share << "%), " << r.wall_seconds << " s\n";
  }
  return r.failed > 0 ? kExitFailed : kExitOk;
}

}  // namespace

void add_bench_command(CLI::App& app, Action& action, const std::string& command_line) {
  auto o = std::make_shared<BenchCliOptions>();
  o->command_line = command_line;
  CLI::App* cmd = app.add_subcommand(
      "bench", "Measure a sweep's configurations in the real renderer into a database");
  CLI::Option* sweep = cmd->add_option("--sweep", o->sweep, "Sweep file (data/sweeps/*.json)");
  CLI::Option* timeline =
      cmd->add_option("--timeline", o->timeline, "Timeline file (data/timelines/*.json): measure every frame of it");
  sweep->excludes(timeline);
  cmd->add_flag("--time-passes", o->time_passes, "With --timeline: glFinish per pass for per-pass times");
  cmd->add_option("--db", o->db, "Performance database (created when missing)")->required();
  cmd->add_flag("--resume", o->resume, "Skip configurations this machine already finished");
  cmd->add_option("--shard", o->shard, "Run slice i of n (i/n, 0-based)")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "The sweep's small `quick` variant (for CI)");
  cmd->add_option("--platform", o->platform, "GL platform")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_option("--lp-threads", o->lp_threads,
                  "llvmpipe rasterizer threads (sets LP_NUM_THREADS; recorded with the rows); 0 "
                  "rasterizes in the calling thread, the most repeatable on a small shared machine")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--pin", o->pin, "Pin the process to these CPUs, e.g. 0-1 or 1 (recorded)");
  cmd->add_flag("--pin-fastest", o->pin_fastest,
                "Frames: before each configuration, pin the drawing thread to the CPU with the "
                "fastest host probe (measure/host_probe.h; the choice and every CPU's probe are "
                "recorded with the rows). Needs --lp-threads 0");
  add_heap_option(*cmd, o->heap);
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] { action = [o] { return run_bench_command(*o); }; });
}

}  // namespace frameplan::cli
