#!/usr/bin/env bash
# scripts/check_layout.py on a small repository of its own: it passes a tree that keeps to
# its design page and names each kind of breach (a room used without leave, a private
# header reached into, a file in no room, a room or target the tree lacks).
set -euo pipefail
check="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
git init -q .
mkdir -p docs a/include/frameplan/a a/src b/src c
cat > docs/design.md <<'MD'
# design

## Rooms

| room | target | files | may use |
|---|---|---|---|
| a | lib_a | a/ | json |
| b | lib_b | b/ | a |

## Libraries

| library | headers |
|---|---|
| json | nlohmann/* |
| ceres | ceres/* |
MD
cat > CMakeLists.txt <<'CM'
add_library(lib_a a/src/a.cpp)
add_library(lib_b b/src/b.cpp)
CM
printf '#pragma once\nint a();\n' > a/include/frameplan/a/a.h
printf '#pragma once\nint a_private();\n' > a/src/detail.h
printf '#include "frameplan/a/a.h"\n#include "detail.h"\n#include <nlohmann/json.hpp>\n#include <vector>\nint a() { return 1; }\n' > a/src/a.cpp
printf '#include "frameplan/a/a.h"\nint b() { return a(); }\n' > b/src/b.cpp
git add -A
expect_ok() {
  if ! out=$(python3 "$check" "$work" 2>&1); then echo "expected a pass: $out"; exit 1; fi
}
expect_fail() {  # $1: text the failure must name
  if out=$(python3 "$check" "$work" 2>&1); then echo "expected a failure naming '$1'"; exit 1; fi
  if ! grep -qF -- "$1" <<<"$out"; then echo "the failure does not name '$1': $out"; exit 1; fi
}
expect_ok
# a may not use b
printf '#include "../../b/src/b.h"\n' > a/src/uses_b.cpp
printf 'int b();\n' > b/src/b.h
git add -A
expect_fail "a/src/uses_b.cpp:1: includes b/src/b.h (room b); room a may not use it"
git rm -q --cached a/src/uses_b.cpp && rm a/src/uses_b.cpp
expect_ok
# b may use a, but not a's private headers
printf '#include "../../a/src/detail.h"\n' > b/src/reach.cpp
git add -A
expect_fail "private to room a"
git rm -q --cached b/src/reach.cpp && rm b/src/reach.cpp
# a library the room may not use
printf '#include <ceres/ceres.h>\n' > b/src/solve.cpp
git add -A
expect_fail "room b may not use ceres"
git rm -q --cached b/src/solve.cpp && rm b/src/solve.cpp
# a file in no room
printf 'int c();\n' > c/c.h
git add -A
expect_fail "c/c.h: in no room"
git rm -q --cached c/c.h && rm c/c.h
expect_ok
# a target the build does not have
sed -i 's/add_library(lib_b/add_library(lib_z/' CMakeLists.txt
expect_fail "target lib_b of room b is no CMake target"
echo "check_layout_test: every breach named, the clean tree passes"
