#!/bin/bash
# The scene inventory in rviz (doc/scene.md): launch/scene.launch on a master of its own, driven by
# scripts/scene_capture.py, which writes OUT/rviz_scene.png and OUT/objects.txt.
#   scripts/scene_capture.sh DEVEL OUT
set -e
devel=${1:?devel space}; out=${2:?output folder}
source "$devel/setup.bash"
here=$(cd "$(dirname "$0")" && pwd)
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
mkdir -p "$out"
roslaunch -p "$port" neurodyn scene.launch > "$out/roslaunch.log" 2>&1 &
launch=$!
trap 'kill -INT $launch 2>/dev/null; wait $launch 2>/dev/null' EXIT
/usr/bin/python3 "$here/scene_capture.py" --out "$out" --rviz "$here/../rviz/neurodyn.rviz"
