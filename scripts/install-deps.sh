#!/usr/bin/env bash
# Installs every Debian 12 package polygmap's build, tests and simulator need.
# Idempotent: packages already present are left as they are. Fails loudly on any error.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: must run as root (apt-get)" >&2
  exit 1
fi

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config git
  # core: linear algebra, images, geometry
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libpng-dev
  libpolyclipping-dev
  # io and command line
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # tests and benchmarks; clang and its runtime for the perception libFuzzer test (ASan + UBSan)
  libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev
  # leg kinematics from URDF (KDL chains are built from urdfdom directly: Debian's kdl_parser
  # library pulls in ROS' rosconsole)
  liburdfdom-dev liborocos-kdl-dev
  # simulator: MuJoCo with headless EGL (surfaceless Mesa, no GPU needed)
  libmujoco-dev libqhull-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgl-dev
  # web report test (tests/report): Debian's Chromium runs the page headless (the page is bundled
  # with the machine's Node.js/npm; without them the report is skipped)
  chromium
  # cluster suite test (tests/slurm): a single-node Slurm on localhost, munge for its authentication
  munge slurmctld slurmd slurm-client
)
# ROS 1 (roscpp, messages, tf2, rosbag, roscore): the polygmap node, sim bridge, replay/export
# commands and tests/ros; genmsg / gencpp / genpy generate ros/kuavo_msgs at build time, rostopic
# and rosbag's player run in tests/ros (all also pulled in by ros-core-dev; named because the build
# and the tests call them directly). Installed unless --no-ros is given (then POLYGMAP_ROS=AUTO
# skips them).
ROS_PACKAGES=(ros-core-dev libtf2-ros-dev librosbag-storage-dev python3-genmsg python3-gencpp python3-genpy
              python3-rostopic python3-rosbag)
[[ " $* " == *" --no-ros "* ]] || PACKAGES+=("${ROS_PACKAGES[@]}")

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps.sh: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "install-deps.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps.sh: done"
