#!/usr/bin/env bash
# Re-measures the reference dataset on this machine and refits the shipped models: every
# sweep in data/sweeps/ that the reference is made of, into one database,
# exported as CSV summaries under data/perf/<machine-id>/. Run it on a quiet machine: the
# summaries record their spread, and noisy ones are flagged, not hidden.
#   scripts/measure_reference.sh [build-dir]     (default build/release; an hour or more)
#   PASSES=3 scripts/measure_reference.sh ...    (a third pass, half as long again: on a
#                                                 host with slow stretches of minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
fp="${1:-build/release}/cli/frameplan"
db="$(mktemp -d)/reference.sqlite"
# Two passes (PASSES), minutes apart: the fit keeps each configuration's fastest median (a
# slow stretch of the machine only slows a row down; on some hosts it lasts seconds, on
# others minutes: data/perf/<machine-id>/README.md) and reports how far the passes disagree
# (model/include/frameplan/model/models_file.h, NoiseFloor::repeated).
for pass in $(seq 1 "${PASSES:-2}"); do
  # shadow_map_size: what accuracy costs in time per map size, each row with its shadow IoU
  # (the models and the reference tables leave its rows out; the report's C4 reads them).
  for sweep in reference objects objects_meshes objects_offscreen objects_wide objects_hd \
    groupings physics particles shadow_map_size; do
    # --lp-threads 0: llvmpipe rasterizes in the calling thread. Its default (a worker
    # thread per core) makes the same configuration differ between runs several times as
    # much as in one thread (scripts/measure_repeatability.sh;
    # data/perf/84017e46351272e3/README.md, "Why one rasterizing thread").
    # --pin-fastest (frames only: the simulations' threaded levels need every core): before
    # each configuration the drawing thread is pinned to the CPU whose host probe is fastest
    # (measure/host_probe.h: on a shared virtual machine one CPU can draw markedly slower
    # than the other for minutes at a time, and an unpinned thread lands on either).
    pin=()
    case "$sweep" in
      reference | objects | objects_meshes | objects_offscreen | objects_wide | objects_hd | \
        groupings | shadow_map_size)
        pin=(--pin-fastest)
        ;;
    esac
    OMP_WAIT_POLICY=passive "$fp" bench --sweep "data/sweeps/$sweep.json" --db "$db" --lp-threads 0 \
      "${pin[@]}" || status=$?
    # Exit 1 means some configurations were refused (a variant this build cannot run, named
    # on stderr); anything else is an error.
    if [[ "${status:-0}" != 0 && "${status:-0}" != 1 ]]; then exit "$status"; fi
    unset status
  done
done
machine="$("$fp" db info "$db" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["machines"][0])')"
mkdir -p "data/perf/$machine"
"$fp" db export "$db" --csv "data/perf/$machine/reference.csv"
"$fp" fit --db "$db" --out "data/models/$machine.json"
echo "data/perf/$machine/reference.csv and data/models/$machine.json written from $db"
