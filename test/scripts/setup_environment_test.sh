#!/usr/bin/env bash
# scripts/setup.sh defaults ROS_HOSTNAME to localhost only on a single machine: a user's
# ROS_HOSTNAME or ROS_IP (the multi-machine recipe) and ROS_MASTER_URI are kept as they are.
set -uo pipefail
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
failures=0
# prints "<ROS_HOSTNAME>|<ROS_IP>|<ROS_MASTER_URI>" after sourcing setup.sh in a clean shell
after_setup() {
  env -i PATH=/usr/bin:/bin HOME="$HOME" ADR_SKIP_BUILD=1 ${ADR_WS:+ADR_WS="$ADR_WS"} "$@" \
    bash -c "source '$repo/scripts/setup.sh' > /dev/null && \
             echo \"\${ROS_HOSTNAME:-}|\${ROS_IP:-}|\${ROS_MASTER_URI:-}\""
}
expect() {
  local label="$1" expected="$2" actual="$3"
  if [[ "$actual" != "$expected" ]]; then
    echo "FAIL: $label: got '$actual', expected '$expected'" >&2
    failures=$((failures + 1))
  else
    echo "ok: $label"
  fi
}
# (the workspace's setup.bash defaults ROS_MASTER_URI to the local master when unset)
expect "nothing set: localhost" "localhost||http://localhost:11311" "$(after_setup)"
expect "ROS_HOSTNAME kept" "robot-a||http://master:11311" \
  "$(after_setup ROS_HOSTNAME=robot-a ROS_MASTER_URI=http://master:11311)"
expect "ROS_IP kept, no hostname forced over it" "|10.0.0.2|http://localhost:11311" \
  "$(after_setup ROS_IP=10.0.0.2)"
# the workspace's package is a folder of links, so rosrun / roslaunch find no file-system loop
loop_output=$(env -i HOME="$HOME" PATH=/usr/sbin:/usr/bin:/sbin:/bin bash -c \
  "source '$ADR_WS/devel/setup.bash' && rosrun adr_imitation adr_train --help &&
   roslaunch --files adr_imitation sim.launch" 2>&1 | grep -c "loop detected" || true)
expect "rosrun and roslaunch without 'File system loop detected'" "0" "$loop_output"
# a Python ROS tool after setup.sh, in a fresh ROS_HOME: no "the rosdep view is empty" (the
# README never asks for `rosdep init`, which needs the network)
fresh_home=$(mktemp -d /tmp/adr_setup_home.XXXXXX)
rosdep_output=$(env -i PATH=/usr/bin:/bin HOME="$HOME" ADR_SKIP_BUILD=1 ROS_HOME="$fresh_home" \
  ${ADR_WS:+ADR_WS="$ADR_WS"} bash -c "source '$repo/scripts/setup.sh' > /dev/null &&
    rosrun nodelet declared_nodelets" 2>&1)
rm -rf "$fresh_home"
expect "no empty rosdep view after setup" "0" "$(grep -c "rosdep view is empty" <<< "$rosdep_output")"
expect "declared_nodelets lists the package's nodelets" "3" \
  "$(grep -c "^adr_imitation/" <<< "$rosdep_output")"
exit $((failures > 0))
