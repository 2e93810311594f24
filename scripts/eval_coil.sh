#!/usr/bin/env bash
# Evaluation on the shared COIL photographs, the neuro-dynamic loop beside the feed-forward baseline:
#   scripts/eval_coil.sh DEVEL_DIR COIL_DIR OUT_DIR PROTOCOL...
# For each protocol: coil_manifest writes OUT_DIR/coil/PROTOCOL/; evaluate measures it in both modes
# (results_MODE.csv, summary_MODE.json there). MODES="dynamic feedforward" by default (also: find, the
# loop told which object to look for), OBJECTS=31-100.
set -euo pipefail
devel=$1 coil=$2 out=$3
shift 3
bin="$devel/lib/neurodyn"
if [ ! -d "$coil" ]; then
  echo "COIL folder not found: $coil (expected ../shared/data/coil-100-31to100; set COIL=...)" >&2
  exit 1
fi
objects=${OBJECTS:-31-100}
modes=${MODES:-dynamic feedforward}
table="$out/coil/summary.md"
mkdir -p "$out/coil"
for protocol in "$@"; do
  dir="$out/coil/$protocol"
  mkdir -p "$dir"
  echo "== $protocol: objects $objects =="
  "$bin/coil_manifest" --coil "$coil" --objects "$objects" --protocol "$protocol" --out "$dir"
  for mode in $modes; do
    "$bin/evaluate" --manifest "$dir/manifest.csv" --mode "$mode" --config config/recognizer.yaml \
      --out "$dir/results_$mode.csv" 2> "$dir/evaluate_$mode.log" | tail -n 1 > "$dir/summary_$mode.json"
    echo "$mode: $(cat "$dir/summary_$mode.json")"
  done
done
# One table of everything measured so far.
/usr/bin/python3 - "$out/coil" > "$table" <<'PY'
import json, pathlib, sys
root = pathlib.Path(sys.argv[1])
print("| protocol | mode | tests | recognised | pose right | median pos err px | median angle err deg | median scale err | undecided | median iterations | ms per image |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for proto in ["clean2", "clean4", "placed", "clutter", "pairs", "scaled"]:
    for mode in ["dynamic", "feedforward", "find"]:
        f = root / proto / f"summary_{mode}.json"
        if not f.exists() or not f.read_text().strip():
            continue
        d = json.loads(f.read_text())
        print(f"| {proto} | {mode} | {d['tests']} | {100*d['recognized']:.1f} % | {100*d['pose_ok']:.1f} % | "
              f"{d['median_pos_err_px']:.1f} | {d['median_angle_err_deg']:.1f} | "
              f"{'' if d.get('median_scale_err') is None else format(100 * d['median_scale_err'], '.1f') + ' %'} | "
              f"{100*d['undecided']:.1f} % | "
              f"{d['median_iterations']:.0f} | {d['ms_per_image']:.1f} |")
PY
cat "$table"
