#!/usr/bin/env bash
# Installs every Debian 12 package frameplan needs to build, test and run.
# Idempotent and quick when everything is present (one dpkg-query, no apt-get update).
# Works as root, or as a user with sudo.
set -euo pipefail

packages=(
  # build tools
  build-essential cmake ninja-build ccache pkg-config git
  # the layout check (scripts/check_layout.py)
  python3
  # libraries (docs/design.md, decision 10)
  libglm-dev libeigen3-dev libceres-dev
  libosmesa6-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgbm-dev
  libbenchmark-dev libgtest-dev libgmock-dev
  libsqlite3-dev sqlite3 nlohmann-json3-dev libcli11-dev libstb-dev
  # figures for the report
  gnuplot-nox
  # the report page test (headless Chromium)
  chromium
  # peers, in tests and benchmarks only
  libfuzzylite-dev libbullet-dev
  # fuzz targets (libFuzzer comes with clang's runtime)
  clang libclang-rt-14-dev libomp-14-dev   # libomp: OpenMP (sim/) when clang builds the tree
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "setup: need root or sudo to install: ${missing[*]}" >&2
    exit 2
  fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
