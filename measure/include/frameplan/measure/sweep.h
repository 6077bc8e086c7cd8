// Sweeps: a file (data/sweeps/*.json) that expands to the configurations a benchmark run
// measures, variants x lights x meshes x resolutions x objects x particles.
//
//   {
//     "name": "reference",
//     "base": { "caster_distance": 20, "budget_fps": 60 },        // scene-spec keys
//     "axes": {
//       "variant": ["shadows.none", "shadows.shadow_map"],        // subsystem.variant
//       "lights": [1, 2, 4, 8, 16],
//       "light_kind": ["dynamic", "static"],
//       "mesh": ["tiger", "car", "shapes", "battleship"],
//       "resolution": [[320, 180], [640, 360]],
//       "objects": [1],
//       "particles": [0]
//     },
//     "exclude": [ { "variant": "shadows.octree_sse", "light_kind": "dynamic" } ],
//     "repetition": { "warmup_frames": 5, "min_frames": 20, "max_frames": 200,
//                     "target_relative_ci": 0.03, "instances": 1 },
//     "quick": { "axes": { "lights": [1, 4], "mesh": ["car"] } },  // --quick overrides
//     "accuracy": false
//   }
//
// Two more for what accuracy costs in time per parameter (data/sweeps/shadow_map_size.json):
// the axis "shadow_map_size" (map or table edges in texels; only for the shadow
// algorithms that have a map, each size within the algorithm's range, or excluded), and
// "accuracy": true, which has `bench` measure each shadow configuration's accuracy
// against the ray cast beside its frame time (bench.h).
//
// Every axis is optional (a missing one takes the base spec's value). Expansion is in a
// fixed order, so configuration i is the same on every machine, and --shard i/n takes
// every n-th configuration from i: slices are disjoint and together complete.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::measure {

struct RepetitionPolicy {
  int warmup_frames = 5;
  int min_frames = 20;
  int max_frames = 200;
  // Stop repeating when the median's 95% interval is within this share of the median.
  double target_relative_ci = 0.03;
  // Summaries whose interval is wider than this share are flagged noisy.
  double noisy_relative_ci = 0.05;
  // Fresh renderer instances (context, renderer, technique) a frame configuration is
  // measured in, their frames interleaved in time (frame_harness.h), to tell an
  // instance's own speed (context, memory placement, thread start) from the machine's
  // speed over time. Where it was tried it did not pay: with llvmpipe's default worker
  // threads, instances interleaved in one window agreed better than the same work measured
  // seconds apart, but more instances per configuration did not make twins agree better.
  // The noise there was the rasterizer's threads waking across the virtual CPUs, not the
  // instance: in one thread (LP_NUM_THREADS=0) the same configuration repeats between runs
  // far more closely (scripts/measure_repeatability.sh; data/perf/84017e46351272e3/README.md).
  // In [1, 16]; the simulation harness ignores it.
  int instances = 1;
  std::string validate() const;  // what is wrong, or ""
};

struct SweepConfig {
  int index = 0;          // position in the full expansion
  std::string key;        // canonical, unique in the sweep: "sweep=...;variant=...;..."
  std::string subsystem;  // "shadows"
  std::string variant;    // "shadows.shadow_map"
  scene::SceneSpec spec;  // what to render
  // Where the spec's shadow_map_size came from in the sweep file, "" when it has none.
  std::string map_size_path;
};

struct Sweep {
  std::string name;
  std::string file;
  RepetitionPolicy repetition;
  bool accuracy = false;  // measure each shadow configuration's accuracy too
  std::vector<SweepConfig> configurations;  // the full expansion (or the quick one)
};

// Reads and expands; throws scene::SpecError naming the file, the JSON path and what was
// expected (unknown axis, unknown variant, bad value, empty expansion, ...).
Sweep load_sweep(const std::string& path, bool quick = false);

struct Shard {
  int index = 0;
  int count = 1;
};
// Parses "i/n" with 0 <= i < n; throws std::invalid_argument.
Shard parse_shard(const std::string& text);
std::vector<SweepConfig> shard_of(const std::vector<SweepConfig>& all, Shard shard);

}  // namespace frameplan::measure
