#!/usr/bin/env bash
# The ROS master stops and a new one starts on the same port while the recogniser runs.
# The node must keep running; the connections made before (image in, recognition out, both peer to
# peer) must keep carrying frames through the outage and after it; and once the new master is up the
# node must be known to it again (include/neurodyn/ros/master_watch.h): its services answer, with the
# view learned before the restart still in the memory, its private parameters are back on the
# parameter server, and a new node that starts after the restart gets its images recognised.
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
# The number of recognitions the probe writing log $1 has counted.
received() { grep -o 'received [0-9]*' "$1" 2>/dev/null | tail -1 | cut -d' ' -f2; }
# Waits until the probe writing log $1 has counted more than $2 recognitions (deadline $3 s).
more_than() {
  local deadline=$((SECONDS + $3))
  while [ $SECONDS -lt "$deadline" ]; do [ "$(received "$1")" -gt "$2" ] 2>/dev/null && return 0; sleep 0.2; done
  return 1
}
# Runs "$@" until it succeeds (deadline $1 s), its output in $tmp/out.
until_ok() {
  local deadline=$((SECONDS + $1))
  shift
  while [ $SECONDS -lt "$deadline" ]; do timeout 10 "$@" > "$tmp/out" 2>&1 && return 0; sleep 0.5; done
  return 1
}
start_master 1 || { echo "FAILED: no master"; exit 1; }
"$node" __name:=recognizer _memory_dir:="$tmp/memory" _image_timeout:=1.0 > "$tmp/node.log" 2>&1 &
npid=$!
pids+=("$npid")
"$probe" > "$tmp/probe1.log" 2>&1 &
probe1=$!
pids+=("$probe1")
more_than "$tmp/probe1.log" 5 60 && ok "recognitions flow" || bad "no recognitions before the restart"
until_ok 20 rosservice call /recognizer/learn "{label: before_restart}" && grep -q 'success: True' "$tmp/out" \
  && ok "learned a view before the restart" || { bad "learn before the restart"; cat "$tmp/out"; }

kill -TERM "$mpid"; wait "$mpid" 2>/dev/null  # (SIGINT is ignored by background jobs of a script)
before=$(received "$tmp/probe1.log")
more_than "$tmp/probe1.log" $((before + 10)) 20 && ok "frames go on while there is no master" \
  || bad "frames stopped without a master"
sleep 3
start_master 2 || bad "second master"
before=$(received "$tmp/probe1.log")
more_than "$tmp/probe1.log" $((before + 10)) 20 && ok "frames go on after the master restarted" \
  || bad "frames stopped after the restart"

# The node registers again within a few of its polls (master_check_period, 1 s).
if until_ok 15 rosservice call /recognizer/list; then
  ok "the node's services are known to the new master"
  grep -q 'before_restart' "$tmp/out" && ok "the view learned before the restart is still there" \
    || { bad "the view learned before the restart is gone"; cat "$tmp/out"; }
else
  bad "the node's services are not known to the new master"
fi
until_ok 5 rosparam get /recognizer/image_timeout && [ "$(cat "$tmp/out")" = "1.0" ] \
  && ok "the node's parameters are back on the parameter server" \
  || { bad "the node's parameters are not on the new parameter server"; cat "$tmp/out"; }
until_ok 5 rosparam get /recognizer/iterations_per_frame && [ "$(cat "$tmp/out")" = "3" ] \
  && ok "the values in use (dynamic_reconfigure) are on the parameter server" \
  || { bad "iterations_per_frame is not on the new parameter server"; cat "$tmp/out"; }

# A node that starts after the restart finds the recogniser only through the new master: its images
# reach the recogniser (whose subscriber must hear of the new publisher), and the recognitions reach
# it (it must find the recogniser's publisher). The old probe is stopped first, so that the answers
# can only be to the new one's images.
kill "$probe1"; wait "$probe1" 2>/dev/null
"$probe" > "$tmp/probe2.log" 2>&1 &
pids+=($!)
more_than "$tmp/probe2.log" 5 30 && ok "a node started after the restart gets its images recognised" \
  || bad "a node started after the restart gets no recognitions"
kill -0 "$npid" 2>/dev/null && ok "the node still runs" || { bad "the node died"; tail -20 "$tmp/node.log"; }
[ $failures -eq 0 ] || { echo "node log:"; tail -20 "$tmp/node.log"; }
echo "master restart: $failures failures"
[ $failures -eq 0 ]
