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
        "median_iterations", "ms_per_image", "ms_per_iteration"]
assert list(d.keys()) == keys, d.keys()
assert d["tests"] == 2 and d["recognized"] == 1.0, d
assert all(0 <= d[k] <= 1 for k in ["recognized", "pose_ok", "undecided"]), d
PY
then ok "good manifest ends on the JSON line"; else bad "good manifest JSON: $last"; fi
[ "$(wc -l < "$tmp/r.csv")" -eq 3 ] && ok "one results row per test" || bad "results rows"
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
else
  echo "skipped: COIL folder absent ($coil)"
fi

echo "$passed passed, $failures failed"
[ $failures -eq 0 ]
