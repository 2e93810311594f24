#!/usr/bin/env bash
# make demo: launch/demo.launch on a master of its own (a port free now), scripts/demo.py against it;
# the driver's exit status is the demo's. Everything it writes goes to OUT (emptied first).
#   scripts/demo.sh DEVEL OUT [demo.py's options]
# DEMO_LAUNCH="view:=camera depth:=true" passes arguments to launch/demo.launch.
set -uo pipefail
devel=$1 out=$2
shift 2
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$out" && mkdir -p "$out"
out=$(cd "$out" && pwd)
# shellcheck disable=SC1091
set +u; source "$devel/setup.bash"; set -u
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOME=$out/ros_home
echo "demo: master on port $port; nodes' output in $out/roslaunch.log"
setsid roslaunch -p "$port" "$here/launch/demo.launch" out:="$out" ${DEMO_LAUNCH:-} > "$out/roslaunch.log" 2>&1 &
launch=$!
stop() { kill -INT -- "-$launch" 2> /dev/null; for _ in $(seq 100); do kill -0 "$launch" 2> /dev/null || return 0; sleep 0.1; done; kill -KILL -- "-$launch" 2> /dev/null; }
trap stop EXIT
/usr/bin/python3 "$here/scripts/demo.py" --out "$out" "$@" ; rc=$?
stop
trap - EXIT
[ -f "$out/demo.bag" ] && echo "demo: rosbag $out/demo.bag ($(du -h "$out/demo.bag" | cut -f1))"
exit $rc
