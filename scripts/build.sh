#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release). Used by test.sh and run.sh.
# In CI (CI=true) warnings are errors.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
shift || true
werror=OFF
[[ "${CI:-}" == "true" ]] && werror=ON
# ccache keys on paths relative to the checkout, so another clone reuses the cache.
export CCACHE_BASEDIR="$PWD"
cmake --preset "$preset" -DFRAMEPLAN_WERROR="$werror" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)" "$@"
