#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the most complete command
# frameplan has so far on the shipped data.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release --target frameplan
fp=build/release/cli/frameplan
"$fp" --version
"$fp" scene check data/scenes/*.json
