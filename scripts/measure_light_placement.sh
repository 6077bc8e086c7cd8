#!/usr/bin/env bash
# What one light's shadow volumes cost depending on where it sits, against the scene
# layout's estimates the cost models read (model/scene/include/frameplan/scene/layout.h):
# the 125-tiger layout at 320x180 with 8 seeded lights; for each light, a scene with one
# static light where that light is at frame 0 is rendered with depth_fail
# (LP_NUM_THREADS=0, 30 frames) and its shadow pass's median printed beside the light's
# estimated volume fill and extrusion span, with the rank correlation of each with the
# cost. About half a minute; run it on a quiet machine.
#   scripts/measure_light_placement.sh [build-dir] [technique]   (default build/release, depth_fail)
set -euo pipefail
cd "$(dirname "$0")/.."
fp="$(pwd)/${1:-build/release}/cli/frameplan"
technique="${2:-depth_fail}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cat > "$dir/layout.json" <<JSON
{ "resolution": [320, 180], "mesh": "tiger", "objects": 125,
  "lights": { "static": 0, "dynamic": 8 }, "caster_distance": 20, "budget_fps": 60 }
JSON
"$fp" scene layout --json "$dir/layout.json" > "$dir/layout.out.json"
python3 - "$dir" "$technique" <<'PY'
import json, sys
d, technique = sys.argv[1], sys.argv[2]
layout = json.load(open(f"{d}/layout.out.json"))
for light in layout["lights"]:
    spec = {"resolution": [320, 180], "mesh": "tiger", "objects": 125,
            "lights": {"static": 1, "dynamic": 0, "positions": [light["position"]]},
            "caster_distance": 20, "budget_fps": 60, "effects": {"shadows": technique}}
    json.dump(spec, open(f"{d}/light{light['index']}.json", "w"))
PY
for i in 0 1 2 3 4 5 6 7; do
  "$fp" scene layout --json "$dir/light$i.json" > "$dir/light$i.layout.json"
  LP_NUM_THREADS=0 "$fp" run --scene "$dir/light$i.json" --frames 30 --json > "$dir/light$i.run.json"
done
python3 - "$dir" "$technique" <<'PY'
import json, sys
d, technique = sys.argv[1], sys.argv[2]
rows = []
for i in range(8):
    est = json.load(open(f"{d}/light{i}.layout.json"))["lights"][0]
    run = json.load(open(f"{d}/light{i}.run.json"))
    rows.append((i, est["position"], est["volume_fill"], est["volume_span_px"],
                 run["passes"]["shadow_ms"]["median"], run["passes"]["shadow_ms"]["mad"]))
print(f"{technique}, 125 tigers at 320x180, one static light at each seeded light's place")
print("light  position                    fill (screens)  span (px)  shadow pass ms (MAD)")
for i, p, fill, span, ms, mad in rows:
    pos = "(" + ", ".join(f"{c:.1f}" for c in p) + ")"
    print(f"{i:<6} {pos:<27} {fill:<15.2f} {span:<10.0f} {ms:.1f} ({mad:.1f})")
def ranks(v):
    order = sorted(range(len(v)), key=lambda k: v[k])
    r = [0] * len(v)
    for n, k in enumerate(order):
        r[k] = n
    return r
def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    n = len(a)
    return 1 - 6 * sum((x - y) ** 2 for x, y in zip(ra, rb)) / (n * (n * n - 1))
cost = [r[4] for r in rows]
print(f"rank correlation with the cost: fill {spearman([r[2] for r in rows], cost):.2f}, "
      f"span {spearman([r[3] for r in rows], cost):.2f}")
PY
