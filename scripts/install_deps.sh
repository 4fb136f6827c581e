#!/usr/bin/env bash
# Installs, with apt-get as root, exactly the Debian packages adr_imitation needs, and only the
# ones that are missing. Fast (a few dpkg queries) when everything is already there.
#   scripts/install_deps.sh            build, run and test dependencies
#   scripts/install_deps.sh --bench    also the PyTorch reference used by the benchmark
#   scripts/install_deps.sh --test     also what only the test suite needs: Slurm and munge,
#                                      for the cluster-sweep test's private single-node Slurm
#                                      (on a systemd machine Debian enables munge's service)
#                                      and stress-ng, which loads every core in the nodelet test
set -euo pipefail

packages=(
  g++ make cmake pkg-config
  ros-core-dev libtf2-ros-dev libroslz4-dev libbz2-dev
  libmujoco-dev libqhull-dev libgl-dev libmujoco-samples
  libgtest-dev libeigen3-dev libyaml-cpp-dev
  libdiagnostic-updater-dev libvisualization-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev
  libnav-msgs-dev libtrajectory-msgs-dev libtf2-msgs-dev libtf2-dev python3-nav-msgs
  python3-trajectory-msgs
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  python3-rostest python3-roslaunch python3-rosparam rosbash python3-tf2-msgs python3-rosbag
  python3-rostopic python3-rosservice
  python3-std-srvs python3-diagnostic-msgs python3-sensor-msgs python3-visualization-msgs
  python3-geometry-msgs libactionlib-dev libactionlib-msgs-dev python3-actionlib-msgs
  python3-actionlib
  libnodeletlib-dev libnodeletlib-tools libnodelet-dev python3-nodelet pluginlib-dev
  clang-format gnuplot-nox clang-14 libclang-rt-14-dev catkin-lint catkin-tools
  python3-rosdep2 iproute2
)
for option in "$@"; do
  case "$option" in
    --bench) packages+=(python3-torch libopenblas0-openmp stress-ng) ;;
    --test) packages+=(slurmctld slurmd slurm-client munge stress-ng) ;;
  esac
done

missing=()
for package in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$package")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "install_deps: missing Debian packages (run as root to install): ${missing[*]}" >&2
  exit 1
fi
echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
