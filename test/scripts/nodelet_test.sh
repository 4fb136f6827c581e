#!/usr/bin/env bash
# The nodelets against the nodes:
#  - `rosrun nodelet declared_nodelets` lists the three classes (with a rosdep view, as after
#    `rosdep init && rosdep update`, built offline here: rospkg needs one to see dependencies);
#  - evaluate.launch with use_nodelets:=false and :=true on the same model and episode seeds
#    gives the same returns (to 1e-9) and lengths, and both launches end cleanly (exit 0, no
#    "REQUIRED process has died" banner);
#  - sim.launch + serve.launch load the simulator and the server into a manager started
#    beforehand (manager:=NAME, as into a driver's manager), and the closed loop runs there
#    (episode results arrive).
#   ADR_WS=<workspace> test/scripts/nodelet_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
work=$(mktemp -d /tmp/adr_nodelet_test.XXXXXX)
fail() { echo "nodelet_test: $*" >&2; exit 1; }
set +u
source "$ADR_WS/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
source "$repo/test/scripts/test_helpers.sh"
source "$repo/scripts/ros_evaluation.sh"
cleanup() {
  [[ -n "${manager_pid:-}" ]] && kill "$manager_pid" 2> /dev/null
  stop_private_master
  rm -rf "$work"
}

offline_rosdep_view "$work/rosdep" || fail "cannot build the offline rosdep view"
declared=$(cd "$work" && timeout 60 rosrun nodelet declared_nodelets 2>&1)
for class in SimNodelet PolicyServerNodelet EvaluatorNodelet; do
  grep -qx "adr_imitation/$class" <<< "$declared" ||
    fail "declared_nodelets does not list adr_imitation/$class: $declared"
done

make_tiny_model "$work" || fail "building the model: $(tail -3 "$work/tools.log")"
start_private_master "$work/roscore.log"
trap cleanup EXIT
for mode in false true; do
  why=$(cd "$work" && ADR_EVAL_EPISODES=3 check_evaluate_launch "$work" "$mode" seed:=4200 \
    use_nodelets:=$mode) || fail "$why"
done
# same seeds, same returns and lengths (columns 4 seed, 5 return, 7 length)
paste -d, "$work/scores_false.csv" "$work/scores_true.csv" | awk -F, 'NR > 1 {
    d = $5 - $14; if (d < 0) d = -d
    if ($4 != $13 || $7 != $16 || d > 1e-9) { print "episode " $3 ": node " $5 " (" $7 \
      " steps), nodelet " $14 " (" $16 " steps)"; bad = 1 } }
  END { exit bad }' > "$work/diff.txt" || fail "the modes differ: $(cat "$work/diff.txt")"

# into a manager that was there before (a driver's), by name. /use_sim_time is set first: a
# process reads it once, when it starts
rosparam set /use_sim_time true
(cd "$work" && exec rosrun nodelet nodelet manager __name:=driver_manager > "$work/manager.log" 2>&1) &
manager_pid=$!
rostopic echo -n 2 /adr/episode_result > "$work/results.txt" 2> /dev/null &
echo_pid=$!
(cd "$work" && exec timeout 120 roslaunch --wait adr_imitation serve.launch model:="$work/model.adr" \
  sim:=true use_nodelets:=true manager:=/driver_manager > "$work/serve.log" 2>&1) &
launch_pid=$!
for _ in $(seq 600); do
  kill -0 "$echo_pid" 2> /dev/null || break
  sleep 0.1
done
kill -INT "$launch_pid" 2> /dev/null
wait "$launch_pid" 2> /dev/null
kill "$echo_pid" 2> /dev/null
[[ $(grep -c "episode_return" "$work/results.txt") -eq 2 ]] ||
  fail "no closed loop in the driver's manager: $(tail -20 "$work/serve.log") $(tail -5 "$work/manager.log")"
echo "nodelet_test: 3 nodelets declared; node and nodelet modes agree on 3 episodes; loaded into an existing manager"
