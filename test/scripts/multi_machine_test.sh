#!/usr/bin/env bash
# The README's multi-machine recipe on two network namespaces joined by a veth pair (two
# "machines" on one host, Debian's iproute2): the master on 10.231.0.1, the policy server on
# 10.231.0.2 with ROS_IP set and scripts/setup.sh sourced (which must keep ROS_IP and
# ROS_MASTER_URI). From the master's side, the server's latched ~active_model must arrive. As
# a control, the same server with ROS_HOSTNAME=localhost (what an overriding setup did) must
# not be reachable. Needs root (ip netns).
#   ADR_WS=<workspace> test/scripts/multi_machine_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
suffix=$$
a="adr_master_$suffix" b="adr_robot_$suffix"
work=$(mktemp -d /tmp/adr_multi_machine.XXXXXX)
cleanup() {
  ip netns pids "$a" 2> /dev/null | xargs -r kill 2> /dev/null
  ip netns pids "$b" 2> /dev/null | xargs -r kill 2> /dev/null
  sleep 0.5
  ip netns del "$a" 2> /dev/null
  ip netns del "$b" 2> /dev/null
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "multi_machine_test: $*" >&2; exit 1; }

ip netns add "$a" && ip netns add "$b" || fail "cannot create network namespaces (root needed)"
ip link add "va$suffix" type veth peer name "vb$suffix" || fail "cannot create a veth pair"
ip link set "va$suffix" netns "$a" && ip link set "vb$suffix" netns "$b"
ip -n "$a" addr add 10.231.0.1/24 dev "va$suffix" && ip -n "$b" addr add 10.231.0.2/24 dev "vb$suffix"
for ns in "$a" "$b"; do ip -n "$ns" link set lo up; done
ip -n "$a" link set "va$suffix" up && ip -n "$b" link set "vb$suffix" up

# a model from the tools (no master needed)
(set +u; source "$ADR_WS/devel/setup.bash"; source "$repo/test/scripts/test_helpers.sh"
  make_tiny_model "$work") || fail "building the model: $(tail -3 "$work/tools.log")"

master_uri=http://10.231.0.1:11311
in_ns() {  # NS VARIABLES... -- COMMAND: a clean environment with the workspace sourced
  local ns="$1"
  shift
  ip netns exec "$ns" env -i HOME="$HOME" PATH="$PATH" ROS_HOME="$work/ros_home" "$@"
}
in_ns "$a" ROS_IP=10.231.0.1 bash -c "source '$ADR_WS/devel/setup.bash' && roscore -p 11311" \
  > "$work/roscore.log" 2>&1 &
for _ in $(seq 150); do
  in_ns "$a" ROS_IP=10.231.0.1 ROS_MASTER_URI=$master_uri bash -c \
    "source '$ADR_WS/devel/setup.bash' && rosparam list" > /dev/null 2>&1 && break
  sleep 0.2
done

# the robot: the README's recipe, ROS_IP and ROS_MASTER_URI set before scripts/setup.sh
serve() {  # extra environment for the server
  in_ns "$b" ROS_MASTER_URI=$master_uri ADR_WS="$ADR_WS" ADR_SKIP_BUILD=1 "$@" bash -c \
    "source '$repo/scripts/setup.sh' > /dev/null && echo \"ROS_IP=\$ROS_IP ROS_HOSTNAME=\${ROS_HOSTNAME:-}\" &&
     exec rosrun adr_imitation policy_server_node _model_path:='$work/model.adr'"
}
listen() {
  in_ns "$a" ROS_IP=10.231.0.1 ROS_MASTER_URI=$master_uri bash -c \
    "source '$ADR_WS/devel/setup.bash' && timeout 20 rostopic echo -n 1 /policy_server/active_model"
}
serve ROS_IP=10.231.0.2 > "$work/server.log" 2>&1 &
server=$!
# setup.sh prints the variables once it is sourced (seconds on a loaded machine)
for _ in $(seq 300); do grep -q "^ROS_IP=" "$work/server.log" && break; sleep 0.1; done
grep -q "ROS_IP=10.231.0.2 ROS_HOSTNAME=$" "$work/server.log" ||
  fail "setup.sh changed the robot's ROS_IP / ROS_HOSTNAME: $(head -2 "$work/server.log")"
received=$(listen 2>&1)
grep -q "model.adr" <<< "$received" ||
  fail "the master's side did not receive /policy_server/active_model: $received; server: $(tail -5 "$work/server.log")"
echo "multi_machine_test: ROS_IP kept; the server on 10.231.0.2 is reachable from 10.231.0.1"
kill "$server" 2> /dev/null
wait "$server" 2> /dev/null

# control: a server that registers as localhost cannot be reached from the other machine
serve ROS_HOSTNAME=localhost > "$work/server_localhost.log" 2>&1 &
sleep 3
received=$(listen 2>&1)
if grep -q "model.adr" <<< "$received"; then
  fail "control failed: a server registered as localhost was reachable (the test proves nothing)"
fi
echo "multi_machine_test: control: with ROS_HOSTNAME=localhost the server is unreachable, as expected"
