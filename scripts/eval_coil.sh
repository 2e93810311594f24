#!/usr/bin/env bash
# Feed-forward evaluation on the shared COIL photographs:
#   scripts/eval_coil.sh BUILD_DIR COIL_DIR OUT_DIR PROTOCOL...
# For each protocol: coil_manifest writes OUT_DIR/coil/PROTOCOL/, evaluate measures it and writes
# results.csv and summary.json there; the JSON line is also printed.
set -euo pipefail
build=$1 coil=$2 out=$3
shift 3
bin="$build/devel/lib/neurodyn"
if [ ! -d "$coil" ]; then
  echo "COIL folder not found: $coil (expected ../shared/data/coil-100-31to100; set COIL=...)" >&2
  exit 1
fi
objects=${OBJECTS:-31-100}
for protocol in "$@"; do
  dir="$out/coil/$protocol"
  mkdir -p "$dir"
  echo "== $protocol: objects $objects =="
  "$bin/coil_manifest" --coil "$coil" --objects "$objects" --protocol "$protocol" --out "$dir"
  "$bin/evaluate" --manifest "$dir/manifest.csv" --mode feedforward \
    --config config/recognizer.yaml --out "$dir/results.csv" | tee "$dir/evaluate.log"
  tail -n 1 "$dir/evaluate.log" > "$dir/summary.json"
done
