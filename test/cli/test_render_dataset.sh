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
[ "$(head -1 "$tmp/r9/manifest.csv")" = "split,image,label,x,y,angle,scale,symmetry" ] && ok "manifest header" || bad "manifest header"
# The first three catalogue objects are lying boxes: alike turned by half a circle, at scale 1.
awk -F, 'NR > 1 && ($7 != "1" || $8 != "2") {exit 1}' "$tmp/r9/manifest.csv" \
  && ok "scale and symmetry columns from the catalogue" || bad "scale or symmetry column"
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

# clutter9: robot9's places and turns of each target among 4 to 6 other catalogue objects.
if "$render" --protocol clutter9 --objects 3 --out "$tmp/c9" > /dev/null 2> "$tmp/err"; then ok "clutter9 runs"; else bad "clutter9: $(cat "$tmp/err")"; fi
if /usr/bin/python3 - "$tmp/r9" "$tmp/c9" <<'PY'
import csv, math, pathlib, sys
import numpy as np
from PIL import Image
r9, c9 = (pathlib.Path(a) for a in sys.argv[1:3])
alone = {r["image"].replace("test_", "clutter_"): r for r in csv.DictReader(open(r9 / "manifest.csv")) if r["split"] == "test"}
rows = list(csv.DictReader(open(c9 / "manifest.csv")))
assert sum(r["split"] == "train" for r in rows) == 3
tests = [r for r in rows if r["split"] == "test"]
images = list(dict.fromkeys(r["image"] for r in tests))
assert len(images) == 27 and set(images) == set(alone), (len(images), set(images) ^ set(alone))
extra = 0
for image in images:
    answers = [r for r in tests if r["image"] == image]
    target, a = answers[0], alone[image]
    # The target first, where robot9 puts it alone (its mask at least 90 % visible here).
    assert target["label"] == a["label"] and target["angle"] == a["angle"], (target, a)
    assert math.hypot(float(target["x"]) - float(a["x"]), float(target["y"]) - float(a["y"])) < 5, (target, a)
    extra += len(answers) - 1
    # Other objects around it: the scene differs from robot9's well beyond the target.
    px = lambda d, f: np.asarray(Image.open(d / f).convert("RGB"), dtype=np.int16)
    differs = (np.abs(px(c9, image) - px(r9, a["image"])).max(axis=2) > 40).mean()
    assert differs > 0.04, (image, differs)
assert extra >= 1, "no learned object around any target is an alternative answer"
PY
then ok "clutter9: targets where robot9 has them, among other objects"; else bad "clutter9 scenes"; fi
if "$evaluate" --manifest "$tmp/c9/manifest.csv" --mode feedforward > "$tmp/json" 2> "$tmp/err" \
   && tail -1 "$tmp/json" | grep -q '"tests": 27'; then ok "evaluate reads clutter9"; else bad "evaluate: $(cat "$tmp/err" "$tmp/json")"; fi

# Bad input: a one-line error and a non-zero exit.
if "$render" --protocol nine --out "$tmp/x" > /dev/null 2> "$tmp/err"; then bad "unknown protocol accepted"; else
  grep -q "robot9, pairs or clutter9" "$tmp/err" && ok "unknown protocol refused" || bad "message: $(cat "$tmp/err")"; fi
if "$render" --protocol robot9 > /dev/null 2> "$tmp/err"; then bad "missing --out accepted"; else ok "missing --out refused"; fi
if "$render" --protocol robot9 --objects 99 --out "$tmp/y" > /dev/null 2> "$tmp/err"; then bad "too many objects accepted"; else ok "too many objects refused"; fi

echo "$passed passed, $failures failed"
[ "$failures" = 0 ]
