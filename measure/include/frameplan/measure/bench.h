// `frameplan bench`: runs a sweep's configurations through the frame harness into the
// performance database, one transaction per configuration.
//
// A killed run (even kill -9) loses only the configuration in flight: every finished one
// is committed whole, and --resume skips the configurations this machine has already
// finished in the database (by their sweep keys), so rerunning completes the sweep with
// nothing lost and nothing twice. Progress goes to the given stream: done/total, the
// configuration, its median and interval, the rate and the time left.
//
// A sweep with "accuracy": true (sweep.h) also measures each shadow configuration's
// accuracy against the ray cast (render/shadows/accuracy.h) at three frames and stores it
// beside the frame time: summaries shadow_iou (every light's counted pixels pooled),
// shadow_recall and shadow_iou_min (the worst light with a reference shadow of 200
// counted pixels or more), each over the three frames, and per frame in the features'
// "accuracy".
#pragma once

#include <iosfwd>
#include <string>

#include "frameplan/measure/frame_harness.h"
#include "frameplan/measure/sweep.h"

namespace frameplan::measure {

struct BenchOptions {
  std::string db_path;
  bool resume = false;
  Shard shard;
  HarnessOptions harness;  // repetition is taken from the sweep
  std::string git_revision;
  std::string command_line;
};

struct BenchReport {
  int total = 0;  // configurations in this shard
  int measured = 0;
  int skipped = 0;  // already in the database (--resume)
  int failed = 0;   // could not be rendered (named on the progress stream)
  int noisy = 0;    // measured but wider than the noisy threshold
  double wall_seconds = 0;
};

// Checks what only the renderer knows: each map size against its algorithm (one with a
// map, within its range). Throws scene::SpecError naming the sweep file, the value's JSON
// path and what was expected; run_bench calls it before measuring anything.
void check_sweep(const Sweep& sweep);

BenchReport run_bench(const Sweep& sweep, const BenchOptions& options, std::ostream& progress);

}  // namespace frameplan::measure
