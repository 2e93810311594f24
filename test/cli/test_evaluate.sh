#!/usr/bin/env bash
# The evaluate and coil_manifest tools as a user runs them:
#   test_evaluate.sh EVALUATE COIL_MANIFEST COIL_DIR
# Bad input gets a one-line error and a non-zero exit; a good manifest ends on the JSON line; on the
# real COIL photographs (when present) a small run recognises what it should.
set -uo pipefail
evaluate=$1 coil_manifest=$2 coil=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0 passed=0
ok() { passed=$((passed + 1)); echo "ok: $1"; }
bad() { failures=$((failures + 1)); echo "FAILED: $1"; }

# A 64 x 64 binary PPM with a coloured square: OpenCV reads it like any image.
ppm() {
  { printf 'P6\n64 64\n255\n'
    for ((y = 0; y < 64; y++)); do
      for ((x = 0; x < 64; x++)); do
        if ((x > 16 && x < 48 && y > 20 && y < 44)); then printf "\\x$1"; else printf '\x00\x00\x00'; fi
      done
    done; } > "$2"
}
ppm 'c8\x20\x20' "$tmp/red.ppm"
ppm '\x20\x20\xc8' "$tmp/blue.ppm"
printf 'not an image' > "$tmp/garbage.png"

expect_error() {  # name, expected message part, manifest text, [extra args]
  local name=$1 want=$2 text=$3
  shift 3
  printf '%s' "$text" > "$tmp/m.csv"
  local err
  err=$("$evaluate" --manifest "$tmp/m.csv" "$@" 2>&1 >/dev/null)
  local rc=$?
  if [ $rc -ne 0 ] && [[ "$err" == *"$want"* ]] && [ "$(printf '%s' "$err" | wc -l)" -le 1 ]; then
    ok "$name"
  else
    bad "$name (exit $rc, stderr: $err)"
  fi
}

H='split,image,label,x,y,angle'
GOOD="$H
train,red.ppm,red,32,32,0
train,blue.ppm,blue,32,32,0
test,blue.ppm,blue,32,32,0
test,red.ppm,red,32,32,0
"
printf '%s' "$GOOD" > "$tmp/m.csv"
last=$("$evaluate" --manifest "$tmp/m.csv" --out "$tmp/r.csv" 2>/dev/null | tail -n 1)
if /usr/bin/python3 - "$last" <<'PY'
import json, sys
d = json.loads(sys.argv[1])
keys = ["tests", "recognized", "pose_ok", "median_pos_err_px", "median_angle_err_deg", "undecided",
        "median_iterations", "ms_per_image", "ms_per_iteration", "median_scale_err"]
assert list(d.keys()) == keys, d.keys()
assert d["tests"] == 2 and d["recognized"] == 1.0, d
assert all(0 <= d[k] <= 1 for k in ["recognized", "pose_ok", "undecided"]), d
assert d["median_scale_err"] < 0.05, d  # the test images are the learned ones, at their size
PY
then ok "good manifest ends on the JSON line"; else bad "good manifest JSON: $last"; fi
[ "$(wc -l < "$tmp/r.csv")" -eq 3 ] && ok "one results row per test" || bad "results rows"
[ "$(head -1 "$tmp/r.csv")" = "image,expected,predicted,x,y,angle,pos_err_px,angle_err_deg,recognized,pose_ok,iterations,ms,scale,expected_scale" ] \
  && ok "results columns" || bad "results columns: $(head -1 "$tmp/r.csv")"

# The scale and symmetry columns. Each colour rectangle looks the same turned by half a circle, so of
# the expected angles 0 and 180 one is about half a circle from the estimate: with symmetry 2 both are
# right, without symmetry (the 6-column manifest) at most one is. Blue, told symmetry 0 (any angle),
# is right at any angle, but it is expected 1.5 times its learned size: its pose is right only when
# the size tolerance admits the estimate (the test image is the learned one, at its learned size).
H8='split,image,label,x,y,angle,scale,symmetry'
printf '%s\n' "$H8" "train,red.ppm,red,32,32,0,1,2" "train,blue.ppm,blue,32,32,0,1,0" \
  "test,red.ppm,red,32,32,0,1,2" > "$tmp/s0.csv"
printf '%s\n' "$H8" "train,red.ppm,red,32,32,0,1,2" "train,blue.ppm,blue,32,32,0,1,0" \
  "test,red.ppm,red,32,32,180,,2" "test,blue.ppm,blue,32,32,77,1.5,0" > "$tmp/s180.csv"
printf '%s\n' "$H" "train,red.ppm,red,32,32,0" "test,red.ppm,red,32,32,0" > "$tmp/n0.csv"
printf '%s\n' "$H" "train,red.ppm,red,32,32,0" "test,red.ppm,red,32,32,180" > "$tmp/n180.csv"
for f in s0 s180 n0 n180; do
  "$evaluate" --manifest "$tmp/$f.csv" --out "$tmp/$f.out" 2>/dev/null | tail -n 1 > "$tmp/$f.json"
done
"$evaluate" --manifest "$tmp/s180.csv" --scale-tol 0.5 2>/dev/null | tail -n 1 > "$tmp/s180_tol.json"
if /usr/bin/python3 - "$tmp" <<'PY'
import csv, json, pathlib, sys
t = pathlib.Path(sys.argv[1])
j = {f: json.loads((t / f"{f}.json").read_text()) for f in ["s0", "s180", "n0", "n180", "s180_tol"]}
assert j["s0"]["pose_ok"] == 1.0, j["s0"]
assert j["s180"]["recognized"] == 1.0 and j["s180"]["pose_ok"] == 0.5, j["s180"]  # blue: size wrong
assert j["s180_tol"]["pose_ok"] == 1.0, j["s180_tol"]
assert j["n0"]["pose_ok"] + j["n180"]["pose_ok"] <= 1.0, (j["n0"], j["n180"])
assert j["n0"]["median_angle_err_deg"] + j["n180"]["median_angle_err_deg"] > 150, (j["n0"], j["n180"])
# |1 / 1.5 - 1| for blue, about 0 for red: the median of the two.
assert abs(j["s180"]["median_scale_err"] - 1 / 6) < 0.03, j["s180"]
rows = {r["expected"]: r for r in csv.DictReader(open(t / "s180.out"))}
assert float(rows["blue"]["angle_err_deg"]) == 0.0, rows["blue"]  # symmetry 0: any angle
assert float(rows["blue"]["expected_scale"]) == 1.5 and rows["blue"]["pose_ok"] == "0", rows["blue"]
assert abs(float(rows["blue"]["scale"]) - 1) < 0.05 and float(rows["red"]["expected_scale"]) == 1.0, rows
assert float(rows["red"]["angle_err_deg"]) <= 90.0, rows["red"]
PY
then ok "scale and symmetry columns judged"; else bad "scale and symmetry: $(cat "$tmp"/*.json)"; fi
# --mode find: told which object to look for, each test decides on it, at its place (a square has
# four right angles, so the angle is not checked).
last=$("$evaluate" --manifest "$tmp/m.csv" --mode find 2>/dev/null | tail -n 1)
/usr/bin/python3 -c 'import json, sys; d = json.loads(sys.argv[1]); assert d["tests"] == 2 and d["recognized"] == 1.0 and d["median_pos_err_px"] < 4, d' "$last" \
  && ok "find mode" || bad "find mode: $last"
# --mode scene: the inventory of each image; one object in each, listed at its place.
last=$("$evaluate" --manifest "$tmp/m.csv" --mode scene 2>/dev/null | tail -n 1)
/usr/bin/python3 -c 'import json, sys; d = json.loads(sys.argv[1]); assert list(d)[:5] == ["tests", "objects", "recall", "precision", "pose_ok"] and "median_iterations_per_object" in d and "ms_per_image" in d, d; assert d["tests"] == 2 and d["objects"] == 2 and d["recall"] == 1.0 and d["precision"] == 1.0, d' "$last" \
  && ok "scene mode" || bad "scene mode: $last"

expect_error "missing image" "missing or unreadable" "$H
train,red.ppm,red,32,32,0
test,nowhere.png,red,32,32,0
"
expect_error "unreadable image" "cannot read image" "$H
train,garbage.png,red,32,32,0
test,red.ppm,red,32,32,0
"
expect_error "malformed row" "expected 6 fields" "$H
train,red.ppm,red,32,32
"
expect_error "bad number" "not a finite number" "$H
train,red.ppm,red,3x,32,0
"
expect_error "unknown split" "unknown split 'val'" "$H
val,red.ppm,red,32,32,0
"
expect_error "test before train" "before any train row" "$H
test,red.ppm,red,32,32,0
train,red.ppm,red,32,32,0
"
expect_error "wrong header" "header" "image,label
"
expect_error "scale not positive" "scale '0' must be positive" "$H8
train,red.ppm,red,32,32,0,1,1
test,red.ppm,red,32,32,0,0,1
"
expect_error "train row scaled" "a train row's scale must be 1" "$H8
train,red.ppm,red,32,32,0,2,1
"
expect_error "bad symmetry" "symmetry 'half' is not a whole number" "$H8
train,red.ppm,red,32,32,0,1,half
"
expect_error "symmetry differs within a label" "has symmetry 4 here but 2 on line 2" "$H8
train,red.ppm,red,32,32,0,1,2
test,red.ppm,red,32,32,0,1,4
"
expect_error "bad scale tolerance" "--scale-tol" "$GOOD" --scale-tol x
expect_error "no train rows" "no train rows" "$H
"
expect_error "centre outside the image" "outside" "$H
train,red.ppm,red,500,32,0
test,red.ppm,red,32,32,0
"
expect_error "unknown option" "unknown option" "$GOOD" --speed 3
expect_error "bad tolerance" "--pos-tol" "$GOOD" --pos-tol -1
expect_error "unknown mode" "--mode" "$GOOD" --mode magic
expect_error "find: a test label never trained" "no object 'green'" "$H
train,red.ppm,red,32,32,0
test,blue.ppm,green,32,32,0
" --mode find
printf 'features:\n  downsampel: 2\n' > "$tmp/bad.yaml"
expect_error "bad config" "downsampel" "$GOOD" --config "$tmp/bad.yaml"
err=$("$evaluate" 2>&1 >/dev/null); [ $? -ne 0 ] && [[ "$err" == *"--manifest is required"* ]] \
  && ok "no manifest" || bad "no manifest: $err"

# coil_manifest refuses bad arguments.
"$coil_manifest" --coil "$tmp/none" --objects 31-32 --protocol clean2 --out "$tmp/o" 2>/dev/null \
  && bad "coil_manifest accepted a missing folder" || ok "coil_manifest: missing folder"
"$coil_manifest" --coil "$coil" --objects 31-32 --protocol nonsense --out "$tmp/o" 2>/dev/null \
  && bad "coil_manifest accepted an unknown protocol" || ok "coil_manifest: unknown protocol"

if [ -f "$coil/obj31__0.png" ]; then
  for protocol in clean2 placed pairs; do
    if "$coil_manifest" --coil "$coil" --objects 31-36 --protocol $protocol --out "$tmp/$protocol" >/dev/null; then
      last=$("$evaluate" --manifest "$tmp/$protocol/manifest.csv" 2>/dev/null | tail -n 1)
      if /usr/bin/python3 -c "import json,sys; d=json.loads(sys.argv[1]); sys.exit(0 if d['recognized'] >= 0.7 and d['tests'] > 0 else 1)" "$last"; then
        ok "COIL $protocol on objects 31-36: $last"
      else
        bad "COIL $protocol on objects 31-36: $last"
      fi
    else
      bad "coil_manifest $protocol"
    fi
  done
  # scaled: the learned view at four other sizes, moved and turned; the manifest's scale column.
  if "$coil_manifest" --coil "$coil" --objects 31-33 --protocol scaled --out "$tmp/scaled" >/dev/null; then
    last=$("$evaluate" --manifest "$tmp/scaled/manifest.csv" --mode feedforward --out "$tmp/scaled/r.csv" 2>/dev/null | tail -n 1)
    if /usr/bin/python3 - "$tmp/scaled" "$last" <<'PY'
import csv, json, math, pathlib, struct, sys
d = pathlib.Path(sys.argv[1])
rows = list(csv.DictReader(open(d / "manifest.csv")))
assert list(rows[0].keys()) == ["split", "image", "label", "x", "y", "angle", "scale"], rows[0].keys()
train = [r for r in rows if r["split"] == "train"]
test = [r for r in rows if r["split"] == "test"]
assert len(train) == 3 and all(float(r["scale"]) == 1 and float(r["angle"]) == 0 for r in train)
assert len(test) == 12, len(test)
for obj in ["obj31", "obj32", "obj33"]:
    assert sorted(float(r["scale"]) for r in test if r["label"] == obj) == [0.7, 0.85, 1.2, 1.4]
for r in test:
    png = (d / r["image"]).read_bytes()
    w, h = struct.unpack(">II", png[16:24])
    assert (w, h) == (320, 320), (r, w, h)
    assert math.hypot(float(r["x"]) - 159.5, float(r["y"]) - 159.5) <= 24 + 1.5, r
    assert abs(float(r["angle"])) <= 40, r
j = json.loads(sys.argv[2])
assert j["tests"] == 12 and j["recognized"] >= 0.7 and "median_scale_err" in j, j
res = list(csv.DictReader(open(d / "r.csv")))
assert sorted(float(r["expected_scale"]) for r in res) == sorted(float(r["scale"]) for r in test)
PY
    then ok "COIL scaled on objects 31-33: $last"; else bad "COIL scaled on objects 31-33: $last"; fi
  else
    bad "coil_manifest scaled"
  fi
else
  echo "skipped: COIL folder absent ($coil)"
fi

echo "$passed passed, $failures failed"
[ $failures -eq 0 ]
