#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs frameplan's pipeline end to end
# on the shipped data, writing into out/: validate the scenes, select variants with the
# thesis's rules, render the reference room, measure the quick sweep into a performance
# database, fit cost models to it, predict a scene from them, and replay the thesis's
# transition scenarios against the shipped models and real runs into out/index.html.
#   VALIDATE_RESOLUTION=1920x1080 scripts/run.sh   replays the real runs at the thesis's size
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release --target frameplan
fp=build/release/cli/frameplan
# The report folder out/ is replaced whole by `validate --report` (written as out.tmp and
# renamed), so the pipeline's other products go to build/run/.
work=build/run
mkdir -p "$work"
rm -f "$work"/perf.sqlite "$work"/perf.sqlite-wal "$work"/perf.sqlite-shm
set -x
"$fp" --version
"$fp" scene check data/scenes/*.json
"$fp" select --scene data/scenes/every_subsystem.json --explain \
  --facts gpu_load=0.6,cpu_load=0.5,cpu_can_help=1,others_need_resources=0,higher_overburdens=0,smoothness_drop=0
"$fp" run --scene data/scenes/reference_room.json --frames 30 --png "$work"/reference_room.png
"$fp" bench --sweep data/sweeps/reference.json --db "$work"/perf.sqlite --quick --lp-threads 0
"$fp" db export "$work"/perf.sqlite --csv "$work"/perf.csv
"$fp" fit --db "$work"/perf.sqlite --out "$work"/models.json
"$fp" predict --models "$work"/models.json --scene data/scenes/reference_room.json
"$fp" validate --mode both --report out ${VALIDATE_RESOLUTION:+--resolution "$VALIDATE_RESOLUTION"}
