#!/usr/bin/env bash
# Opens the report in headless Chromium and checks that every image loaded (the page's own
# load handler records the count of images with naturalWidth 0 in body data-images-broken)
# and that every local link (href, src) of the rendered page names an existing file.
#
#   check_report_page.sh FRAMEPLAN_BINARY [WORK_DIR]
#
# Exit status: 0 pass, 1 fail, 77 skipped (no chromium; scripts/setup.sh installs it).
set -euo pipefail

frameplan=${1:?usage: check_report_page.sh FRAMEPLAN_BINARY [WORK_DIR]}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
chromium=""
for c in chromium chromium-browser google-chrome; do
  if command -v "$c" > /dev/null 2>&1; then chromium=$(command -v "$c"); break; fi
done
if [[ -z "$chromium" ]]; then
  echo "SKIP: no chromium on PATH (apt-get install chromium; see scripts/setup.sh)"
  exit 77
fi

out="$work/report"
rm -rf "$out" "$out.tmp"
# Screenshots on (small), accuracy from the run: every kind of image the page can hold.
# --no-transfer: the calibration's evaluation is charted by the same gnuplot path, and checked
# in tests/cli (ReportCli.ChartsTheTransferBetweenTheShippedMachines), in the release build.
"$frameplan" report --out "$out" --screenshots --screenshot-resolution 160x90 --no-transfer > "$work/report.log"

dom="$work/dom.html"
# --virtual-time-budget lets the load event (and its handler) run before the DOM is dumped.
timeout 60 "$chromium" --headless --disable-gpu --no-sandbox --no-first-run \
  --user-data-dir="$work/chromium-profile" --virtual-time-budget=5000 \
  --dump-dom "file://$out/index.html" > "$dom" 2> "$work/chromium.log"

fail=0
images=$(grep -o 'data-images="[0-9]*"' "$dom" | head -1 | grep -o '[0-9]\+' || true)
broken=$(grep -o 'data-images-broken="[0-9]*"' "$dom" | head -1 | grep -o '[0-9]\+' || true)
if [[ -z "$images" || -z "$broken" ]]; then
  echo "FAIL: the page's load handler did not run (no data-images in the dumped DOM)"
  exit 1
fi
expected=$(grep -o '<img ' "$out/index.html" | wc -l)
echo "images: $images on the page ($expected in index.html), broken: $broken"
if [[ "$images" -ne "$expected" || "$images" -lt 1 ]]; then
  echo "FAIL: expected $expected images, the page has $images"; fail=1
fi
if [[ "$broken" -ne 0 ]]; then
  echo "FAIL: images that did not load: $(grep -o 'data-broken-list="[^"]*"' "$dom")"; fail=1
fi
links=0
while IFS= read -r target; do
  [[ -z "$target" ]] && continue
  case "$target" in
    http://* | https://* | mailto:* | '#'*) continue ;;
  esac
  links=$((links + 1))
  if [[ ! -e "$out/${target%%#*}" ]]; then
    echo "FAIL: broken link: $target"; fail=1
  fi
done < <(grep -o -E '(href|src)="[^"]*"' "$dom" | sed -E 's/^(href|src)="//; s/"$//')
echo "local links and sources checked: $links"
[[ $links -ge $expected ]] || { echo "FAIL: fewer links than images"; fail=1; }
if [[ $fail -eq 0 ]]; then
  echo "PASS"
  [[ -z "${2:-}" ]] && rm -rf "$work"
fi
exit $fail
