#!/usr/bin/env bash
# The recogniser on a starved computer: launch/recognizer.launch with its defaults (an input queue of
# one, no bond) but thirty iterations a frame, the launch and every process it starts pinned to one core
# that three busy processes share (the recogniser gets about a quarter of it), fed a rendered picture from the other core faster
# than it can answer. test/cli/overload_probe.py checks that it answers the newest frame, that its
# latency stays bounded, that it keeps recognising and that it is not unloaded; this script checks that
# the launch's processes are still the ones started and that nothing was unloaded or broken.
#   test_overload.sh RENDER_SCENE PROBE   (run inside the devel space's env.sh)
set -uo pipefail
render=$1 probe=$2
export PATH=/usr/bin:$PATH  # the ROS tools need Debian's python3
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
failures=0
bad() { failures=$((failures + 1)); echo "FAILED: $1"; }
if [ -n "${NEURODYN_SANITIZED:-}" ]; then
  echo "SKIPPED: under the sanitizers the nodelet manager is not instrumented (make test runs this test)"
  exit 77
fi
ncpu=$(nproc)
core=$((ncpu - 1))
other=$([ "$ncpu" -gt 1 ] && echo "0-$((ncpu - 2))" || echo 0)
"$render" --scenario "$here/overload_scene.yaml" --out "$tmp/scene.png" > "$tmp/render.log" 2>&1 \
  || { cat "$tmp/render.log"; echo "FAILED: render_scene"; exit 1; }
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOME=$tmp/ros
rosmaster --core -p "$port" > "$tmp/master.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do rosparam list > /dev/null 2>&1 && break; sleep 0.2; done
for _ in 1 2 3; do taskset -c "$core" bash -c 'while :; do :; done' & pids+=($!); done
echo "recogniser and 3 busy processes on core $core of $ncpu; the probe on $other"
# Thirty iterations a frame: the recogniser then answers well below the probe's top feeding rate
# (100 Hz), so that the feed overloads it. (At ten, one view's frame takes about 13 ms on the starved core,
# about 79 Hz: a 100 Hz feed does not overload it.)
taskset -c "$core" roslaunch neurodyn recognizer.launch image:=/overload/image memory_dir:="$tmp/memory" \
  iterations_per_frame:=30 > "$tmp/launch.log" 2>&1 &
launch=$!
pids+=("$launch")
for _ in $(seq 120); do rosservice list 2>/dev/null | grep -q '^/recognizer/learn$' && break; sleep 0.5; done
children() { ps -o pid= --ppid "$launch" | tr -d ' ' | sort | tr '\n' ' '; }
before=$(children)
taskset -c "$other" timeout 150 /usr/bin/python3 "$probe" "$tmp/scene.png" || bad "the probe (above)"
after=$(children)
[ -n "$before" ] && [ "$before" = "$after" ] && echo "ok: the manager and the loader are the processes started ($after)" \
  || bad "the launch's processes changed: '$before' then '$after'"
grep -E -i "bond broken|unloading|died|REQUIRED" "$tmp/launch.log" && bad "the launch log reports the above"
[ $failures -eq 0 ] || { echo "launch log:"; tail -30 "$tmp/launch.log"; }
echo "overload test: $failures failures"
[ $failures -eq 0 ]
