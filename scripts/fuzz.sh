#!/usr/bin/env bash
# Fuzz the FCL reader with libFuzzer (plus ASan and UBSan) for a bounded time.
#
#   scripts/fuzz.sh [SECONDS]      (default 60)
#
# Configures its own clang build in build/fuzz, builds frameplan_fcl_reader_fuzzer, seeds a
# corpus from data/knowledge/*.fcl and the FCL the tests use (below), and runs for SECONDS. Exits
# non-zero when libFuzzer reports a crash, a leak, a timeout or an out-of-memory; the
# reproducer is left in build/fuzz/artifacts/.
set -euo pipefail

seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [[ "$seconds" -lt 1 ]]; then
  echo "usage: $0 [SECONDS]  (a positive whole number; default 60)" >&2
  exit 2
fi

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build/fuzz"
corpus="$build/corpus"
artifacts="$build/artifacts"

if ! command -v clang++ > /dev/null; then
  echo "$0: clang++ not found (install the Debian package clang)" >&2
  exit 2
fi

mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DFRAMEPLAN_BUILD_FUZZERS=ON \
  -DFRAMEPLAN_BUILD_BENCHMARKS=OFF > "$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  exit 2
}
ninja -C "$build" -j2 frameplan_fcl_reader_fuzzer

mkdir -p "$corpus" "$artifacts"
shopt -s nullglob
for f in "$root"/data/knowledge/*.fcl; do
  cp -f "$f" "$corpus/"
done
# Small hand-made seeds covering every construct of the reader.
cat > "$corpus/seed_everything.fcl" <<'FCL'
FUNCTION_BLOCK seed
VAR_INPUT x : REAL; z : REAL; END_VAR
VAR_OUTPUT y : REAL; s : REAL; END_VAR
(* a comment *) // another
FUZZIFY x RANGE := (0 .. 10); TERM a := Triangle 0 2 4; TERM b := Gaussian 5 1 0.5;
  TERM c := (0, 0) (5, 1) (10, 0); TERM d := 3; TERM e := gbell 2 3 5; END_FUZZIFY
FUZZIFY z RANGE := (-1 .. 1); TERM n := Ramp 0 -1; TERM p := Sigmoid 0 5; END_FUZZIFY
DEFUZZIFY y RANGE := (0 .. 1); TERM lo := Trapezoid -inf 0 0.2 0.5; TERM hi := PiShape 0.3 0.5 0.7 1;
  METHOD : COA; ACCU : BSUM; DEFAULT := 0.5 | NC; LOCK : RANGE; END_DEFUZZIFY
DEFUZZIFY s RANGE := (0 .. 1); TERM u := 0.25; TERM v := 0.75; METHOD : COGS; ACCU : UMAX; DEFAULT := nan; END_DEFUZZIFY
RULEBLOCK r AND : PROD; OR : ASUM; ACT : MIN;
  RULE 1 : IF x IS very a AND NOT (z IS n OR z IS somewhat p) THEN y IS lo, s IS u WITH 0.5;
  RULE 2 : IF (x IS b OR x IS c) AND z IS not seldom p THEN y IS hi AND s IS v;
  RULE 3 : if y IS lo then s is v
END_RULEBLOCK
END_FUNCTION_BLOCK
FCL
printf 'FUNCTION_BLOCK\nEND_FUNCTION_BLOCK\n' > "$corpus/seed_empty.fcl"

fuzzer="$build/tests/fuzzy/frameplan_fcl_reader_fuzzer"
if [[ ! -x "$fuzzer" ]]; then
  echo "$0: $fuzzer was not built" >&2
  exit 2
fi
status=0
"$fuzzer" "$corpus" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -artifact_prefix="$artifacts/" -print_final_stats=1 || status=$?
if [[ $status -ne 0 ]]; then
  echo "$0: the fuzzer found a problem (exit $status); reproducer in $artifacts/" >&2
  exit 1
fi
echo "$0: no crash, leak or timeout in ${seconds} s"
