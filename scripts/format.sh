#!/usr/bin/env bash
# Formats every C++ file of ours with .clang-format (Google base). --check only reports.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=(-i)
[[ "${1:-}" == "--check" ]] && mode=(--dry-run --Werror)
git ls-files '*.cpp' '*.h' | xargs -r clang-format "${mode[@]}"
