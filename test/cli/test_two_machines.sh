#!/usr/bin/env bash
# The system over two computers: two network namespaces joined by a veth pair, each with its own
# address in a private test subnet and its own ROS_IP (nothing else is connected to them, so no packet
# leaves this machine). A, the robot's computer: the master, robot_state_publisher, the calibration and
# both controllers (test/cli/two_machines_a.launch). B, the camera's computer: the synthetic camera and
# the recogniser (two_machines_b.launch). test/cli/two_machines_probe.py, on A, teaches, finds, takes the
# link down for 3 s and checks the controllers and the recovery; with tc netem, the same again with
# 50 ms of delay each way. This script checks that no process was restarted or died.
# Needs root (network namespaces); without it the test says so and is skipped (exit status 77).
#   test_two_machines.sh PROBE   (run inside the devel space's env.sh)
set -uo pipefail
probe=$1
export PATH=/usr/bin:$PATH  # the ROS tools and python scripts need Debian's python3
here=$(cd "$(dirname "$0")" && pwd)
if [ -n "${NEURODYN_SANITIZED:-}" ]; then
  echo "SKIPPED: under the sanitizers the controllers' real-time bounds cannot hold (make test runs this test)"
  exit 77
fi
if [ "$(id -u)" -ne 0 ] || ! command -v ip > /dev/null; then
  echo "SKIPPED: network namespaces need root and iproute2's ip (uid $(id -u)); the test did not run"
  exit 77
fi
id=$$
nsa=nd${id}a nsb=nd${id}b ifa=nd${id}a ifb=nd${id}b
# 198.18.0.0/15 is reserved for network tests (RFC 2544); only these two namespaces see it.
ipa=198.18.$((id % 250)).1 ipb=198.18.$((id % 250)).2
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  for _ in $(seq 40); do alive=0; for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break; sleep 0.5; done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  # whatever still runs in the namespaces (a node a launch left behind)
  for ns in "$nsa" "$nsb"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
    ip netns del "$ns" 2>/dev/null
  done
  wait 2>/dev/null
  [ -n "${KEEP_TMP:-}" ] && echo "kept $tmp" || rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
if ! ip netns add "$nsa" 2> "$tmp/netns.err"; then
  echo "SKIPPED: cannot make a network namespace here: $(cat "$tmp/netns.err"); the test did not run"
  exit 77
fi
ip netns add "$nsb" && ip link add "$ifa" type veth peer name "$ifb" && ip link set "$ifa" netns "$nsa" &&
  ip link set "$ifb" netns "$nsb" && ip -n "$nsa" addr add "$ipa/30" dev "$ifa" &&
  ip -n "$nsb" addr add "$ipb/30" dev "$ifb" && ip -n "$nsa" link set lo up && ip -n "$nsb" link set lo up &&
  ip -n "$nsa" link set "$ifa" up && ip -n "$nsb" link set "$ifb" up || { echo "FAILED: setting up the link"; exit 1; }
delay=0
if ip netns exec "$nsa" tc qdisc add dev "$ifa" root netem delay 1ms 2> "$tmp/tc.err"; then
  ip netns exec "$nsa" tc qdisc del dev "$ifa" root
  delay=50
else
  echo "NOTE: tc netem is not available here ($(head -1 "$tmp/tc.err")): the delayed link is not tested"
fi
echo "A $nsa $ipa (master, robot_state_publisher, calibration, controllers); B $nsb $ipb (camera, recogniser)"
master=http://$ipa:11311
run_in() {  # NS IP LOG command...: a process on that computer
  local ns=$1 addr=$2 logf=$3
  shift 3
  ip netns exec "$ns" env ROS_IP="$addr" ROS_MASTER_URI="$master" ROS_HOME="$tmp/ros_$ns" "$@" > "$logf" 2>&1 &
  pids+=($!)
}
run_in "$nsa" "$ipa" "$tmp/a.log" roslaunch -p 11311 "$here/two_machines_a.launch"
for _ in $(seq 120); do
  ip netns exec "$nsa" env ROS_MASTER_URI="$master" ROS_IP="$ipa" rosparam get /robot_description > /dev/null 2>&1 && break
  sleep 0.5
done
run_in "$nsb" "$ipb" "$tmp/b.log" roslaunch "$here/two_machines_b.launch" scenario:="$here/two_machines_scene.yaml" \
  memory_dir:="$tmp/memory"
launch_a=${pids[0]} launch_b=${pids[1]}
# The processes of each computer: the launches' children (nodes), by pid.
nodes() { ps -o pid=,args= --ppid "$1" | awk '{print $1}' | sort | tr '\n' ' '; }
failures=0
bad() { failures=$((failures + 1)); echo "FAILED: $1"; }
ip netns exec "$nsa" env ROS_IP="$ipa" ROS_MASTER_URI="$master" timeout 200 /usr/bin/python3 "$probe" \
  --ns-a "$nsa" --if-a "$ifa" --ns-b "$nsb" --if-b "$ifb" --delay-ms "$delay" > "$tmp/probe.log" 2>&1 &
probe_pid=$!
# once the probe has taught the recogniser, every node of both launches runs
for _ in $(seq 240); do grep -q "^ok: learned mug" "$tmp/probe.log" && break; kill -0 "$probe_pid" 2>/dev/null || break; sleep 0.5; done
before_a=$(nodes "$launch_a") before_b=$(nodes "$launch_b")
wait "$probe_pid" || bad "the probe (below)"
cat "$tmp/probe.log"
after_a=$(nodes "$launch_a") after_b=$(nodes "$launch_b")
[ "$before_a" = "$after_a" ] && [ "$before_b" = "$after_b" ] && [ -n "$after_a" ] && [ -n "$after_b" ] \
  && echo "ok: no node restarted or died (A: $after_a; B: $after_b)" \
  || bad "the nodes changed: A '$before_a' -> '$after_a', B '$before_b' -> '$after_b'"
grep -E "has died|REQUIRED|Bond broken|Unloading" "$tmp/a.log" "$tmp/b.log" && bad "the launch logs report the above"
[ $failures -eq 0 ] || { echo "--- A's launch log"; tail -30 "$tmp/a.log"; echo "--- B's launch log"; tail -30 "$tmp/b.log"; }
echo "two machines test: $failures failures"
[ $failures -eq 0 ]
