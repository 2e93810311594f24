#!/usr/bin/env bash
# Issue 8: the ROS master stops and a new one starts on the same port while the recogniser runs.
# The node must keep running, and the connections made before (image in, recognition out, both
# peer to peer) must keep carrying frames through the outage and after it.
#   test_master_restart.sh RECOGNIZER_NODE PROBE   (run inside the devel space's env.sh)
set -uo pipefail
node=$1 probe=$2
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOME=$tmp/ros
failures=0
ok() { echo "ok: $1"; }
bad() { failures=$((failures + 1)); echo "FAILED: $1"; }
start_master() {
  rosmaster --core -p "$port" > "$tmp/master$1.log" 2>&1 &
  mpid=$!
  pids+=("$mpid")
  for _ in $(seq 100); do rosparam list > /dev/null 2>&1 && return 0; sleep 0.2; done
  return 1
}
received() { grep -o 'received [0-9]*' "$tmp/probe.log" | tail -1 | cut -d' ' -f2; }
# Waits until the probe has counted more than $1 recognitions (deadline $2 s).
more_than() {
  local deadline=$((SECONDS + $2))
  while [ $SECONDS -lt "$deadline" ]; do [ "$(received)" -gt "$1" ] 2>/dev/null && return 0; sleep 0.2; done
  return 1
}
start_master 1 || { echo "FAILED: no master"; exit 1; }
"$node" __name:=recognizer _memory_dir:="$tmp/memory" _image_timeout:=1.0 > "$tmp/node.log" 2>&1 &
npid=$!
pids+=("$npid")
"$probe" > "$tmp/probe.log" 2>&1 &
pids+=($!)
more_than 5 60 && ok "recognitions flow" || bad "no recognitions before the restart"
kill -TERM "$mpid"; wait "$mpid" 2>/dev/null  # (SIGINT is ignored by background jobs of a script)
before=$(received)
more_than $((before + 10)) 20 && ok "frames go on while there is no master" || bad "frames stopped without a master"
sleep 3
start_master 2 || bad "second master"
before=$(received)
more_than $((before + 10)) 20 && ok "frames go on after the master restarted" || bad "frames stopped after the restart"
kill -0 "$npid" 2>/dev/null && ok "the node still runs" || { bad "the node died"; tail -20 "$tmp/node.log"; }
if timeout 10 rosservice call /recognizer/list > "$tmp/list" 2>&1; then
  echo "info: the node's services are known to the new master"
else
  echo "info: the node's services are not known to the new master (roscpp does not register again)"
fi
[ $failures -eq 0 ] || { echo "node log:"; tail -20 "$tmp/node.log"; }
echo "master restart: $failures failures"
[ $failures -eq 0 ]
