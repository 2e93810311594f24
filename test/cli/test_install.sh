#!/usr/bin/env bash
# The install space as a robot's computer uses it: the package is installed into a scratch prefix,
# then, in a mount namespace where an empty tmpfs hides the source folder and the build and devel
# folders, with nothing but the install's setup.bash sourced:
#   rospack finds the package in the install; rosrun neurodyn render_dataset renders a small robot9 set
#   and rosrun neurodyn evaluate reads it; sim.launch runs the calibration scenario and rosrun neurodyn
#   calibrate finds where the robot stands; recognizer.launch learns the board from the camera;
#   servo.launch loads both controllers.
# Needs root (mount namespaces, tmpfs); without it the test says so and is skipped (exit status 77).
#   test_install.sh BUILD_DIR DEVEL_DIR SOURCE_DIR
#   test_install.sh --inside PREFIX WORK      (run by the above inside the namespace)
set -uo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin  # Debian's python3 for the ROS tools

if [ "${1:-}" = "--inside" ]; then
  prefix=$2 work=$3
  failures=0
  ok() { echo "ok: $1"; }
  bad() { failures=$((failures + 1)); echo "FAILED: $1"; }
  # Only the install's environment: whatever the caller had sourced is dropped.
  for v in $(env | sed -n 's/^\(ROS_[A-Z_]*\|CMAKE_PREFIX_PATH\|PYTHONPATH\|LD_LIBRARY_PATH\|PKG_CONFIG_PATH\)=.*/\1/p'); do
    unset "$v"
  done
  set +u; source "$prefix/setup.bash"; set -u
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://localhost:$port ROS_HOME=$work/ros_home
  share=$(rospack find neurodyn 2>&1)
  [ "$share" = "$prefix/share/neurodyn" ] && ok "rospack find neurodyn: $share" || bad "rospack find neurodyn: $share"
  for d in "$src" "$build" "$devel"; do
    [ -z "$(ls -A "$d" 2>/dev/null)" ] && ok "$d is out of reach (empty)" || bad "$d can still be read"
  done

  # The dataset tools: a tiny robot9 set, evaluated.
  if rosrun neurodyn render_dataset --protocol robot9 --objects 2 --out "$work/r9" > "$work/render.log" 2>&1; then
    ok "rosrun neurodyn render_dataset (catalogue and URDF from the share folder)"
  else bad "render_dataset: $(tail -3 "$work/render.log")"; fi
  if rosrun neurodyn evaluate --manifest "$work/r9/manifest.csv" --mode feedforward > "$work/eval.json" 2> "$work/eval.err" \
     && tail -1 "$work/eval.json" | grep -q '"tests": 18'; then
    ok "rosrun neurodyn evaluate: $(tail -1 "$work/eval.json" | cut -c1-90)"
  else bad "evaluate: $(tail -3 "$work/eval.err") $(tail -1 "$work/eval.json" 2>/dev/null)"; fi

  pids=()
  stop_all() {  # the launches, by their pids: SIGINT as roslaunch expects, SIGKILL after 15 s
    [ ${#pids[@]} -gt 0 ] || return 0
    kill -INT "${pids[@]}" 2>/dev/null
    (sleep 15 && kill -KILL "${pids[@]}") > /dev/null 2>&1 &
    local watchdog=$!
    wait "${pids[@]}" 2>/dev/null
    kill "$watchdog" 2>/dev/null
    pids=()
  }
  trap stop_all EXIT
  launch() {  # LOG ARGS...: roslaunch neurodyn ARGS in the background (the first starts the master)
    local logf=$1
    shift
    roslaunch -p "$port" neurodyn "$@" > "$logf" 2>&1 &
    pids+=($!)
  }
  wait_for() {  # SECONDS COMMAND...: until the command succeeds
    local n=$1
    shift
    for _ in $(seq $((2 * n))); do "$@" > /dev/null 2>&1 && return 0; sleep 0.5; done
    return 1
  }

  # sim.launch on the calibration scenario, with the package's calibration catalogue.
  launch "$work/sim.log" sim.launch scenario:=calibration catalogue:="$share/config/calibration_catalogue.yaml"
  if wait_for 60 timeout 5 rostopic echo -n 1 /camera/camera_info; then ok "sim.launch: camera_info is published"
  else bad "sim.launch: no camera_info in 60 s: $(tail -5 "$work/sim.log")"; fi
  wait_for 20 rosparam get /robot_description && ok "sim.launch: robot_description from the installed URDF" \
    || bad "sim.launch: no robot_description"
  # The robot stands where the package's config/calibration.yaml says (the scenario's default place).
  if timeout 150 rosrun neurodyn calibrate _output:="$work/calibration.yaml" > "$work/calibrate.log" 2>&1 &&
     python3 - "$work/calibration.yaml" "$share/config/calibration.yaml" <<'PY'
import sys, yaml
found, known = (yaml.safe_load(open(f)) for f in sys.argv[1:3])
off = max(abs(a - b) for a, b in zip(found["translation"], known["translation"]))
print("calibrate: %s, %.1f mm from config/calibration.yaml" % (found["translation"], 1e3 * off))
sys.exit(0 if off < 0.02 else 1)
PY
  then ok "rosrun neurodyn calibrate wrote $work/calibration.yaml"
  else bad "calibrate: $(tail -5 "$work/calibrate.log")"; fi

  # recognizer.launch on the camera with the installed config/recognizer.yaml: it learns the board.
  launch "$work/recognizer.log" recognizer.launch image:=/camera/image_raw camera_info:=/camera/camera_info \
    memory_dir:="$work/memory"
  learned=""
  for _ in $(seq 40); do
    out=$(timeout 10 rosservice call /recognizer/learn "{label: board}" 2>&1)
    if printf '%s' "$out" | grep -q 'success: True'; then learned=$out; break; fi
    sleep 1
  done
  [ -n "$learned" ] && ok "recognizer.launch: $(printf '%s' "$learned" | grep message | cut -c1-100)" \
    || bad "recognizer.launch: learn did not succeed: $out; $(tail -5 "$work/recognizer.log")"

  # servo.launch with the installed config/servo.yaml: both controllers load and say their state.
  launch "$work/servo.log" servo.launch
  for c in gaze_controller grasp_approach; do
    if wait_for 40 timeout 5 rostopic echo -n 1 /$c/state; then ok "servo.launch: /$c/state is published"
    else bad "servo.launch: no /$c/state: $(tail -5 "$work/servo.log")"; fi
  done
  if grep -E "has died|Failed to load" "$work"/sim.log "$work"/recognizer.log "$work"/servo.log; then
    bad "the launch logs report the above"
  fi
  stop_all
  trap - EXIT
  echo "install test: $failures failures"
  [ $failures -eq 0 ]
  exit
fi

build=${1:?usage: test_install.sh BUILD_DIR DEVEL_DIR SOURCE_DIR} devel=${2:?} src=${3:?}
skip() { echo "SKIPPED: $1; the test did not run"; exit 77; }
[ -z "${NEURODYN_SANITIZED:-}" ] ||
  skip "an instrumented install needs ASan preloaded into ROS's own executables (make test runs this test)"
{ [ "$(id -u)" -eq 0 ] && command -v unshare > /dev/null; } ||
  skip "hiding the source tree needs root and util-linux's unshare (uid $(id -u))"
tmp=$(mktemp -d)
trap '[ -n "${KEEP_TMP:-}" ] && echo "kept $tmp" || rm -rf "$tmp"' EXIT
case $tmp in "$src"/* | "$build"/* | "$devel"/*) echo "FAILED: the scratch folder $tmp lies in the tree it hides"; exit 1 ;; esac
if ! DESTDIR=$tmp/root cmake --install "$build" > "$tmp/install.log" 2>&1; then
  echo "FAILED: cmake --install"; tail -20 "$tmp/install.log"; exit 1
fi
# The configured install prefix (CMAKE_INSTALL_PREFIX), under DESTDIR: setup.bash finds its own folder.
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
inst=$tmp/root$prefix
[ -f "$inst/setup.bash" ] || { echo "FAILED: no setup.bash in $inst"; exit 1; }
echo "installed into $inst ($(find "$inst" -type f | wc -l) files)"
cp "$0" "$tmp/test_install.sh"
mkdir -p "$tmp/work"
# The namespace's mounts stay in it (private propagation); each folder gets an empty tmpfs over it.
unshare --mount --propagation private env src="$src" build="$build" devel="$devel" bash -c '
  for d in "$build" "$devel" "$src"; do  # the inner folders first: once the source is hidden they are gone
    [ -d "$d" ] || continue
    mount -t tmpfs -o size=1m,mode=0555 neurodyn-hidden "$d" || exit 70
  done
  cd "$1" && exec bash "$1/test_install.sh" --inside "$2" "$1/work"' bash "$tmp" "$inst"
status=$?
[ $status -eq 70 ] && skip "cannot mount a tmpfs in a mount namespace here"
exit $status
