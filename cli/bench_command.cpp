// frameplan bench --sweep SWEEP.json --db FILE.sqlite [--resume] [--shard i/n] [--quick]
// Runs a sweep through the frame harness into the performance database.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "frameplan/measure/bench.h"
#include "frameplan_version.h"

namespace frameplan::cli {
namespace {

struct BenchCliOptions {
  std::string sweep, db, shard = "0/1", platform = "osmesa", command_line;
  bool resume = false, quick = false, json = false;
};

int run_bench_command(const BenchCliOptions& o) {
  const measure::Sweep sweep = measure::load_sweep(o.sweep, o.quick);
  measure::BenchOptions b;
  b.db_path = o.db;
  b.resume = o.resume;
  b.shard = measure::parse_shard(o.shard);
  b.harness.platform = *render::parse_platform(o.platform);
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
  cmd->add_option("--sweep", o->sweep, "Sweep file (data/sweeps/*.json)")->required();
  cmd->add_option("--db", o->db, "Performance database (created when missing)")->required();
  cmd->add_flag("--resume", o->resume, "Skip configurations this machine already finished");
  cmd->add_option("--shard", o->shard, "Run slice i of n (i/n, 0-based)")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "The sweep's small `quick` variant (for CI)");
  cmd->add_option("--platform", o->platform, "GL platform")
      ->check(CLI::IsMember({"osmesa", "egl"}))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Print one JSON document on stdout");
  cmd->callback([o, &action] { action = [o] { return run_bench_command(*o); }; });
}

}  // namespace frameplan::cli
