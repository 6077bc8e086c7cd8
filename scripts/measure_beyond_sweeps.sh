#!/usr/bin/env bash
# Measures scenes at counts and sizes no sweep has (data/scenes/beyond/) in the real
# renderer and sets each beside the models' prediction and 90% interval: how the fitted
# models do away from the rows they were fitted on.
#   scripts/measure_beyond_sweeps.sh [build-dir] [models]
# (default build/release and data/models/<this machine's key>.json, else default.json;
# a few minutes). Run it on a quiet machine.
#
# The host drifts: a shared host can have slow stretches of minutes in which geometry-heavy
# frames take markedly longer (data/perf/6aec72d885c7b916/README.md). So every scene is run
# right after a ruler (data/scenes/beyond/ruler.json, a configuration of the objects
# sweep), on each CPU in turn, in two passes, and the fastest of the four kept, with the
# ruler of its run beside it: compare the ruler with the dataset's own value for it (the
# first line printed names its configuration) before reading the errors.
set -euo pipefail
cd "$(dirname "$0")/.."
fp="${1:-build/release}/cli/frameplan"
models="${2:-}"
if [[ -z "$models" ]]; then
  key="$("$fp" predict --scene data/scenes/beyond/ruler.json --json 2>&1 >/dev/null |
    sed -n 's/.*fitted on this CPU (--models [^ ]*\/models\/\([0-9a-f]*\)\.json.*/\1/p' | head -1)"
  models="data/models/${key:-default}.json"
fi
[[ -f "$models" ]] || models=data/models/default.json
out="$(mktemp -d)"
median() { python3 -c 'import json,sys; print(json.load(sys.stdin)["frame_ms"]["median"])'; }
for pass in 1 2; do
  for scene in data/scenes/beyond/*.json; do
    [[ "$scene" == */ruler.json ]] && continue
    frames=12
    [[ "$scene" == *_base.json ]] && frames=20
    for cpu in 0 1; do
      # One rasterizing thread, as the rows were measured (scripts/measure_reference.sh).
      ruler="$(LP_NUM_THREADS=0 taskset -c "$cpu" "$fp" run --scene data/scenes/beyond/ruler.json \
        --frames 20 --warmup 3 --no-pass-times --json 2>/dev/null | median)"
      ms="$(LP_NUM_THREADS=0 taskset -c "$cpu" "$fp" run --scene "$scene" --frames "$frames" \
        --warmup 3 --no-pass-times --json 2>/dev/null | median)"
      echo "$(basename "$scene" .json) $ms $ruler" >>"$out/runs.txt"
    done
  done
done
for scene in data/scenes/beyond/*.json; do
  "$fp" predict --models "$models" --scene "$scene" --json 2>/dev/null >"$out/$(basename "$scene" .json).predict.json"
done
python3 - "$out" "$models" <<'EOF'
import json, os, sys
out, models = sys.argv[1], sys.argv[2]
best = {}
for line in open(os.path.join(out, "runs.txt")):
    name, ms, ruler = line.split()
    if name not in best or float(ms) < best[name][0]:
        best[name] = (float(ms), float(ruler))
def predicted(name):
    d = json.load(open(os.path.join(out, name + ".predict.json")))
    return d["frame_ms"], d["low_ms"], d["high_ms"]
r = predicted("ruler")
print(f"models {models}; the ruler predicted at {r[0]:.2f} ms (its rows in the dataset: "
      "config sweep=objects;variant=frame.base;lights=8;light_kind=dynamic;mesh=tiger;"
      "resolution=320x180;objects=25)")
print("| scene | measured (ms) | ruler (ms) | predicted [90%] | error | inside |")
print("|---|---|---|---|---|---|")
inside = 0
for name in sorted(best):
    ms, ruler = best[name]
    p, lo, hi = predicted(name)
    inside += lo <= ms <= hi
    print(f"| {name} | {ms:.1f} | {ruler:.2f} | {p:.1f} [{lo:.1f}, {hi:.1f}] | "
          f"{100 * (p - ms) / ms:+.0f}% | {'yes' if lo <= ms <= hi else 'no'} |")
print(f"{inside} of {len(best)} inside their 90% intervals")
EOF
rm -rf "$out"
