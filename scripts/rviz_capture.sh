#!/usr/bin/env bash
# Headless rviz capture: starts Xvfb on a free display, rviz with a configuration, waits, and writes the
# screen to a PNG.  The ROS master and the topics must already be up (ROS_MASTER_URI).
#   scripts/rviz_capture.sh CONFIG.rviz OUT.png [SECONDS_TO_SETTLE] [MORE_OUT.png INTERVAL_S ...]
set -euo pipefail
config=$1 out=$2 settle=${3:-8}
display=""
for n in $(seq 90 140); do
  if [ ! -e /tmp/.X11-unix/X$n ] && [ ! -e /tmp/.X$n-lock ]; then display=":$n"; break; fi
done
[ -n "$display" ] || { echo "rviz_capture: no free X display" >&2; exit 1; }
Xvfb "$display" -screen 0 1500x1000x24 -nolisten tcp > /dev/null 2>&1 &
xvfb=$!
cleanup() { kill "${rviz:-}" 2> /dev/null || true; kill "$xvfb" 2> /dev/null || true; }
trap cleanup EXIT
for _ in $(seq 50); do [ -e "/tmp/.X11-unix/X${display#:}" ] && break; sleep 0.1; done
# Mesa's software renderer: no GPU needed.
DISPLAY=$display LIBGL_ALWAYS_SOFTWARE=1 rviz -d "$config" > /tmp/rviz_capture_$$.log 2>&1 &
rviz=$!
sleep "$settle"
kill -0 "$rviz" 2> /dev/null || { echo "rviz_capture: rviz exited; see /tmp/rviz_capture_$$.log" >&2; exit 1; }
mkdir -p "$(dirname "$out")"
DISPLAY=$display import -window root "$out"
echo "rviz_capture: wrote $out"
