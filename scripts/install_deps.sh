#!/usr/bin/env bash
# Installs the Debian packages neurodyn needs, only those that are missing; idempotent.
# See ../shared/ROS-ON-DEBIAN.md for why these and the traps already found.
set -euo pipefail
PACKAGES=(
  cmake g++ make pkg-config
  catkin ros-core-dev libroscpp-dev libroslib-dev ros-message-generation ros-message-runtime
  libnodelet-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev libimage-transport-dev libcv-bridge-dev
  libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libstd-srvs-dev libvisualization-msgs-dev
  libdiagnostic-updater-dev libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  libtf2-dev libtf2-ros-dev libtf2-geometry-msgs-dev libtf2-eigen-dev libimage-geometry-dev
  python3-roslaunch rosbash python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-std-srvs
  libopencv-dev libeigen3-dev libyaml-cpp-dev zlib1g-dev
  googletest libgtest-dev python3-rostest librostest-dev
  imagemagick libbenchmark-dev python3-matplotlib
  # the simulation (OSMesa renderer, URDF/KDL robot, SyntheticCamera nodelet, sim.launch)
  libosmesa6-dev libassimp-dev liburdf-dev libkdl-parser-dev liborocos-kdl-dev
  libnodeletlib-dev libnodelet-dev libnodeletlib-tools pluginlib-dev libimage-transport-dev
  libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev libtf2-ros-dev libimage-geometry-dev
  libroslib-dev ros-robot-state-publisher python3-roslaunch rosbash
  # servo (ViSP control laws, KDL chains), GazeController and GraspApproach nodelets
  libvisp-dev liborocos-kdl-dev libkdl-parser-dev libtf2-ros-dev libimage-geometry-dev
  # make fuzz: clang with libFuzzer (Debian 12 ships it in libclang-rt-dev) and clang's OpenMP
  # headers (libomp-dev: ViSP's CMake configuration adds -fopenmp, so Eigen includes omp.h, which
  # g++ brings and clang does not); each names the default clang's version (clang-14 on Debian 12)
  clang libclang-rt-dev libomp-dev
  # make soak (scripts/soak.py reads the recogniser's diagnostics and roscpp's topic statistics)
  python3-diagnostic-msgs python3-rosgraph-msgs
  # make demo (scripts/demo.py: rospy, tf2, numpy, PIL for the GIF; rosbag; rviz under Xvfb,
  # captured with ImageMagick's import)
  python3-rospy python3-rospkg python3-yaml python3-numpy python3-pil python3-tf2-ros python3-rosbag
  python3-visualization-msgs python3-sensor-msgs python3-geometry-msgs python3-std-srvs
  rviz xvfb xauth x11-apps imagemagick
  # several computers and an overloaded one (test/cli/test_two_machines.sh: ip netns, ip link, tc
  # netem; test/cli/test_overload.sh: taskset)
  iproute2 util-linux
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
