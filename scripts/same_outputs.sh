#!/usr/bin/env bash
# Whether a change left frameplan's results alone: the outputs of two executables (before
# and after a refactor), diffed apart from dates, revisions and the folders they ran in.
#   scripts/same_outputs.sh BEFORE_EXE AFTER_EXE [WORK_DIR]
# Compared: both shipped datasets refitted (db import + fit: the models files and fit's
# report), the model-mode validation (--json) and the report (--no-accuracy: accuracy is
# measured, so it varies). Exit 0 when they are the same, 1 with the differences shown.
set -euo pipefail
before_exe=$(realpath "$1")
after_exe=$(realpath "$2")
work=${3:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
outputs() {  # EXE DIR
  local fp=$1 out=$2
  rm -rf "$out" && mkdir -p "$out"
  for m in $(ls data/perf); do
    [ -f "data/perf/$m/reference.csv" ] || continue
    "$fp" db import --csv "data/perf/$m/reference.csv" "$out/$m.sqlite" > /dev/null 2>&1
    "$fp" fit --db "$out/$m.sqlite" --out "$out/$m.models.json" > "$out/$m.fit.txt" 2>&1
    rm -f "$out/$m".sqlite*
  done
  "$fp" validate --json > "$out/validate.json" 2> /dev/null || true
  "$fp" report --no-accuracy --no-transfer --out "$out/report" > "$out/report.txt" 2>&1 || true
  # What differs between any two runs: the time, the revision, the folder.
  find "$out" -type f \( -name '*.json' -o -name '*.txt' -o -name '*.md' -o -name '*.html' \) -print0 |
    xargs -0 sed -i -E "s#$out#OUT#g; s#\"created_at\": \"[^\"]*\"#\"created_at\": \"\"#; s#Revision: [0-9a-f]+(-dirty)?#Revision: REV#g"
}
outputs "$before_exe" "$work/before"
outputs "$after_exe" "$work/after"
if diff -r -x '*.svg' -x '*.dat' -x '*.gp' "$work/before" "$work/after"; then
  echo "same_outputs: the same ($work)"
else
  echo "same_outputs: the outputs differ ($work)"
  exit 1
fi
