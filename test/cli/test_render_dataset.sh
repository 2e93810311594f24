#!/usr/bin/env bash
# render_dataset as a user runs it, and its manifest through evaluate:
#   test_render_dataset.sh RENDER_DATASET EVALUATE
set -uo pipefail
render=$1 evaluate=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0
ok() { passed=$((passed + 1)); echo "ok: $1"; }
bad() { failures=$((failures + 1)); echo "FAILED: $1"; }

# robot9 on three objects: 3 train rows, 27 test rows, one image each, the header of evaluate's format.
if "$render" --protocol robot9 --objects 3 --out "$tmp/r9" > "$tmp/out" 2>&1; then ok "robot9 runs"; else bad "robot9: $(cat "$tmp/out")"; fi
[ "$(head -1 "$tmp/r9/manifest.csv")" = "split,image,label,x,y,angle" ] && ok "manifest header" || bad "manifest header"
[ "$(grep -c '^train,' "$tmp/r9/manifest.csv")" = 3 ] && ok "3 train rows" || bad "train rows"
[ "$(grep -c '^test,' "$tmp/r9/manifest.csv")" = 27 ] && ok "27 test rows" || bad "test rows"
[ "$(ls "$tmp/r9/images" | wc -l)" = 30 ] && ok "30 images" || bad "images: $(ls "$tmp/r9/images" | wc -l)"
# Training views are centred: x within a few pixels of the image centre, angle 0.
awk -F, '$1=="train" && ($4 < 310 || $4 > 330 || $6 != "0.00") {exit 1}' "$tmp/r9/manifest.csv" \
  && ok "training views centred, canonical" || bad "training views not centred"
# The same command writes the same images (deterministic rendering).
"$render" --protocol robot9 --objects 3 --out "$tmp/r9b" > /dev/null 2>&1
if diff -r "$tmp/r9" "$tmp/r9b" > /dev/null; then ok "deterministic"; else bad "two runs differ"; fi
# evaluate accepts it and ends on its JSON line.
if "$evaluate" --manifest "$tmp/r9/manifest.csv" --mode feedforward > "$tmp/json" 2> "$tmp/err" \
   && tail -1 "$tmp/json" | grep -q '"tests": 27'; then ok "evaluate reads robot9"; else bad "evaluate: $(cat "$tmp/err" "$tmp/json")"; fi

# pairs: two answers per scene image.
"$render" --protocol pairs --objects 3 --pairs 4 --out "$tmp/p" > /dev/null 2>&1
[ "$(grep -c '^test,' "$tmp/p/manifest.csv")" = 8 ] && ok "pairs: 8 answer rows" || bad "pairs rows"
[ "$(grep '^test,' "$tmp/p/manifest.csv" | cut -d, -f2 | sort -u | wc -l)" = 4 ] && ok "pairs: 4 images" || bad "pairs images"

# Bad input: a one-line error and a non-zero exit.
if "$render" --protocol nine --out "$tmp/x" > /dev/null 2> "$tmp/err"; then bad "unknown protocol accepted"; else
  grep -q "robot9 or pairs" "$tmp/err" && ok "unknown protocol refused" || bad "message: $(cat "$tmp/err")"; fi
if "$render" --protocol robot9 > /dev/null 2> "$tmp/err"; then bad "missing --out accepted"; else ok "missing --out refused"; fi
if "$render" --protocol robot9 --objects 99 --out "$tmp/y" > /dev/null 2> "$tmp/err"; then bad "too many objects accepted"; else ok "too many objects refused"; fi

echo "$passed passed, $failures failed"
[ "$failures" = 0 ]
