#!/usr/bin/env bash
# tests/docs/check_doc_commands.py on a small repository of its own: a page whose commands
# parse passes; a wrong flag, a missing file and a failing quick command are each named
# with the page and line.
set -euo pipefail
check="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
frameplan="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/docs" "$work/data"
printf '{"resolution": [64, 36], "mesh": "car", "objects": 1, "lights": {"static": 0, "dynamic": 1}, "effects": {}}\n' \
  > "$work/data/s.json"
cat > "$work/README.md" <<'MD'
# t

```sh
frameplan scene check data/s.json
frameplan bench --sweep data/s.json --db out.sqlite --quick
frameplan db info out.sqlite
```
MD
printf '# d\n' > "$work/docs/a.md"
python3 "$check" "$frameplan" "$work" > /dev/null
expect_fail() {  # $1: the page's text, $2: what the failure must name
  printf '# d\n\n```sh\n%s\n```\n' "$1" > "$work/docs/a.md"
  if out=$(python3 "$check" "$frameplan" "$work" 2>&1); then echo "expected a failure for: $1"; exit 1; fi
  if ! grep -qF -- "$2" <<<"$out"; then echo "the failure does not name '$2': $out"; exit 1; fi
}
expect_fail "frameplan predict --scene data/s.json --no-such-flag" "docs/a.md:4: \`frameplan predict --scene data/s.json --no-such-flag\` does not parse"
expect_fail "frameplan scene check data/missing.json" "docs/a.md:4:"
expect_fail "frameplan fuzzy eval data/s.json --inputs data/s.json" "exits 2"
echo "check_doc_commands_test: each broken command named with its page and line"
