#!/usr/bin/env bash
# Rewrites the renderer's golden images, data/golden/render/<name>.png, and the shadow
# algorithms' ones, data/golden/shadows/<variant>.png (tests/render/shadows_render_test.cpp),
# the quality groupings' ones, data/golden/groupings/<subsystem>_<variant>.png
# (tests/render/groupings_golden_test.cpp),
# from the current
# renderer, ON PURPOSE: the golden tests (tests/render/golden_test.cpp) only compare and
# never write. Each image is frame 2 (--warmup 2 --frames 1) of <name>.scene.json on
# OSMesa, as the tests render it; tolerances live in <name>.tolerance.json.
#   scripts/regenerate_goldens.sh            uses build/release/cli/frameplan
#   FRAMEPLAN_BIN=path/to/frameplan scripts/regenerate_goldens.sh
# Review the new images (git diff data/golden) before committing them.
set -euo pipefail
cd "$(dirname "$0")/.."
fp=${FRAMEPLAN_BIN:-build/release/cli/frameplan}
if [[ ! -x "$fp" ]]; then
  echo "regenerate_goldens: $fp not found; build it (scripts/build.sh release --target frameplan)" \
       "or set FRAMEPLAN_BIN" >&2
  exit 2
fi
for scene in data/golden/render/*.scene.json data/golden/shadows/*.scene.json \
             data/golden/groupings/*.scene.json; do
  png=${scene%.scene.json}.png
  "$fp" run --scene "$scene" --warmup 2 --frames 1 --platform osmesa --png "$png" >/dev/null
  echo "wrote $png"
done
