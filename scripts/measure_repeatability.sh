#!/usr/bin/env bash
# How well this machine repeats a frame measurement, and whether measuring each
# configuration in several fresh renderer instances helps (measure/sweep.h `instances`).
# 48 frame.base configurations (2, 4, 8 lights x static/dynamic x 4 meshes x 2
# resolutions); static and dynamic lights are the same work for the base frame, so each
# static/dynamic pair is one configuration measured twice, seconds apart. Runs 1 and 3
# instances twice each, alternating, and prints each run's |twin difference| and how the
# same configuration differs between runs. About a minute; run it on a quiet machine.
#   scripts/measure_repeatability.sh [build-dir]     (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
fp="$(pwd)/${1:-build/release}/cli/frameplan"
dir="$(mktemp -d)"
for k in 1 3; do
  cat > "$dir/twins_k$k.json" <<JSON
{ "name": "twins_k$k", "base": { "caster_distance": 20, "budget_fps": 60 },
  "axes": { "variant": ["frame.base"], "lights": [2, 4, 8], "light_kind": ["dynamic", "static"],
            "mesh": ["tiger", "car", "shapes", "battleship"], "resolution": [[320, 180], [640, 360]] },
  "repetition": { "warmup_frames": 3, "min_frames": 15, "max_frames": 60,
                  "target_relative_ci": 0.03, "instances": $k } }
JSON
done
for round in a b; do
  for k in 1 3; do
    "$fp" bench --sweep "$dir/twins_k$k.json" --db "$dir/k$k$round.sqlite" > "$dir/k$k$round.log" 2>&1
    "$fp" db export "$dir/k$k$round.sqlite" --csv "$dir/k$k$round.csv" > /dev/null 2>&1
  done
done
python3 - "$dir" <<'PY'
import csv, json, statistics, sys
d = sys.argv[1]
def rows(name):
    return [r for r in csv.DictReader(open(f"{d}/{name}.csv")) if r["metric"] == "frame_ms"]
def medians(name):
    return {r["config_key"].split(";", 1)[1]: float(r["median"]) for r in rows(name)}
def q(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(p * len(v)))]
for name in ["k1a", "k3a", "k1b", "k3b"]:
    m = medians(name)
    twins = [abs(m[k.replace("light_kind=dynamic", "light_kind=static")] - v) / v
             for k, v in m.items() if "light_kind=dynamic" in k]
    line = (f"{name[1]} instance(s), run {name[2]}: |twin difference| median "
            f"{100 * statistics.median(twins):.1f}%, p90 {100 * q(twins, 0.9):.1f}%")
    if name[1] == "3":
        spread = [json.loads(r["features_json"])["instance_spread"] for r in rows(name)]
        line += (f"; spread of the 3 instances' medians median {100 * statistics.median(spread):.1f}%,"
                 f" p90 {100 * q(spread, 0.9):.1f}%")
    print(line)
for a, b in [("k1a", "k1b"), ("k3a", "k3b")]:
    A, B = medians(a), medians(b)
    diff = [abs(B[k] - v) / v for k, v in A.items()]
    print(f"same configuration, runs {a} and {b}: median {100 * statistics.median(diff):.1f}%,"
          f" p90 {100 * q(diff, 0.9):.1f}%")
PY
rm -rf "$dir"
