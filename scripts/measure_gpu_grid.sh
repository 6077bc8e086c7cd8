#!/usr/bin/env bash
# What the GPU physics step costs on either side of its hashed grid's table growing, against
# the cost models (model/include/frameplan/model/work_features.h, gpu_grid_buckets): the
# sphere room at 125 to 1600 bodies (data/sweeps/physics_grid.json: 512 and 513, 1024 and
# 1025 bodies, where the table doubles; none of these counts but 125, 250, 500 and 1000 is
# in the reference dataset), physics.gpu.off and .low, 120 steps each (LP_NUM_THREADS=0),
# each printed beside the shipped models' prediction and the step at each doubling. Under
# a minute; run it on a quiet machine.
#   scripts/measure_gpu_grid.sh [build-dir] [models]   (default build/release, the shipped models)
set -euo pipefail
cd "$(dirname "$0")/.."
fp="$(pwd)/${1:-build/release}/cli/frameplan"
models="${2:-data/models/default.json}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$fp" bench --sweep data/sweeps/physics_grid.json --db "$dir/grid.sqlite" --lp-threads 0 \
  > "$dir/bench.log" 2>&1
"$fp" db export "$dir/grid.sqlite" --csv "$dir/grid.csv" > /dev/null
python3 - "$dir" "$fp" "$models" <<'PY'
import csv, json, subprocess, sys
d, fp, models = sys.argv[1:4]
measured = {}
for r in csv.DictReader(open(f"{d}/grid.csv")):
    if r["metric"] == "frame_ms":
        measured[(r["variant"], int(r["objects"]))] = float(r["median"])
def predicted(variant, n):
    spec = {"mesh": "shapes", "objects": n, "lights": {"static": 0, "dynamic": 1},
            "resolution": [1920, 1080], "budget_fps": 60,
            "effects": {"physics": variant.split(".", 1)[1]}}
    json.dump(spec, open(f"{d}/s.json", "w"))
    out = json.loads(subprocess.check_output([fp, "predict", "--models", models,
                                              "--scene", f"{d}/s.json", "--json"]))
    return next(p["ms"] for p in out["parts"] if p["variant"] == variant)
for variant in sorted({v for v, _ in measured}):
    print(f"{variant}: bodies, buckets, measured ms, predicted ms, measured / predicted")
    rows = {}
    for n in sorted(n for v, n in measured if v == variant):
        b = 1
        while b < max(1024, 2 * n):
            b *= 2
        m, p = measured[(variant, n)], predicted(variant, n)
        rows[n] = (m, p)
        print(f"  {n:5d} {b:5d} {m:8.4f} {p:8.4f} {m / p:6.3f}")
    for a, b in ((512, 513), (1024, 1025)):
        if a in rows and b in rows:
            print(f"  {a} -> {b} bodies: measured {rows[b][0] / rows[a][0] - 1:+.1%}, "
                  f"predicted {rows[b][1] / rows[a][1] - 1:+.1%}")
PY
