#!/usr/bin/env bash
# How well this machine repeats a frame measurement in three set-ups: llvmpipe's default
# worker threads (LP_NUM_THREADS unset: one per core) with glibc's default heap trimming;
# rasterizing in the calling thread (LP_NUM_THREADS=0) with the heap trimmed (`bench --heap
# trim`, the set-up of the datasets measured before the heap was kept); and LP_NUM_THREADS=0 with
# the heap kept resident (bench's default since, measure/heap.h). 48 frame.base
# configurations (2, 4, 8 lights x static/dynamic x 4 meshes x 2 resolutions), each set-up
# measured 4 times, the set-ups alternating; prints, per set-up, how the same
# configuration differs between runs (every pair of runs) and between its twins (static
# and dynamic lights, the same work for the base frame, seconds apart in one run).
# A few minutes; run it on a quiet machine.
#   scripts/measure_repeatability.sh [build-dir]     (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
fp="$(pwd)/${1:-build/release}/cli/frameplan"
dir="$(mktemp -d)"
cat > "$dir/twins.json" <<JSON
{ "name": "twins", "base": { "caster_distance": 20, "budget_fps": 60 },
  "axes": { "variant": ["frame.base"], "lights": [2, 4, 8], "light_kind": ["dynamic", "static"],
            "mesh": ["tiger", "car", "shapes", "battleship"], "resolution": [[320, 180], [640, 360]] },
  "repetition": { "warmup_frames": 3, "min_frames": 15, "max_frames": 30,
                  "target_relative_ci": 0.03 } }
JSON
for run in 1 2 3 4; do
  env -u LP_NUM_THREADS "$fp" bench --sweep "$dir/twins.json" --db "$dir/default$run.sqlite" --heap trim > /dev/null 2>&1
  "$fp" bench --sweep "$dir/twins.json" --db "$dir/trim$run.sqlite" --lp-threads 0 --heap trim > /dev/null 2>&1
  "$fp" bench --sweep "$dir/twins.json" --db "$dir/one$run.sqlite" --lp-threads 0 > /dev/null 2>&1
  for setup in default trim one; do
    "$fp" db export "$dir/$setup$run.sqlite" --csv "$dir/$setup$run.csv" > /dev/null 2>&1
  done
done
python3 - "$dir" <<'PY'
import csv, itertools, statistics, sys
d = sys.argv[1]
def medians(name):
    return {r["config_key"].split(";", 1)[1]: (float(r["median"]), float(r["count"]))
            for r in csv.DictReader(open(f"{d}/{name}.csv")) if r["metric"] == "frame_ms"}
def q(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(p * len(v)))]
def pct(v):
    return (f"median {100 * statistics.median(v):.1f}%, p90 {100 * q(v, 0.9):.1f}%, "
            f"p95 {100 * q(v, 0.95):.1f}%")
for setup, label in [("default", "LP_NUM_THREADS unset, heap trimmed"),
                     ("trim", "LP_NUM_THREADS=0, heap trimmed"),
                     ("one", "LP_NUM_THREADS=0, heap resident")]:
    runs = [medians(f"{setup}{i}") for i in range(1, 5)]
    between = [abs(b[k][0] / a[k][0] - 1) for a, b in itertools.combinations(runs, 2) for k in a]
    twins = [abs(m[k.replace("light_kind=dynamic", "light_kind=static")][0] / v[0] - 1)
             for m in runs for k, v in m.items() if "light_kind=dynamic" in k]
    frame = statistics.mean(v[0] for m in runs for v in m.values())
    frames = statistics.mean(v[1] for m in runs for v in m.values())
    print(f"{label}: between runs {pct(between)}; twins {pct(twins)}; "
          f"mean frame {frame:.2f} ms, {frames:.0f} frames per configuration")
PY
rm -rf "$dir"
