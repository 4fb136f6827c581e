#!/usr/bin/env bash
# The nodelets against the nodes:
#  - `rosrun nodelet declared_nodelets` lists the three classes (with a rosdep view, as after
#    `rosdep init && rosdep update`, built offline here: rospkg needs one to see dependencies);
#  - evaluate.launch with use_nodelets:=false and :=true on the same model and episode seeds
#    gives the same returns (to 1e-9) and lengths, and both launches end cleanly (exit 0, no
#    "REQUIRED process has died" banner);
#  - the same with a model whose data spec composes two sources (/adr/observation and
#    /joint_states, max_slop 1 ms): equal returns in both modes, and no "could not compose" and
#    no forward time jump in any log (lockstep runs sim time far faster than wall time);
#  - serve.launch with its template (an Action and a command per observation) answering
#    evaluate.launch policy_server:=false twice: the same returns both times, equal to
#    in-process `adr_evaluate` on the same seeds;
#  - sim.launch + serve.launch load the simulator and the server into a manager started
#    beforehand (manager:=NAME, as into a driver's manager), and the closed loop runs there
#    under `stress-ng --cpu <cores>` for ADR_NODELET_SOAK seconds (default 60): both nodelets
#    stay loaded and episode results keep arriving to the end.
#   ADR_WS=<workspace> test/scripts/nodelet_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
work=$(mktemp -d /tmp/adr_nodelet_test.XXXXXX)
failures=0
# a failure of a setup step ends the test; of a check, it is counted and the test goes on
fail() { echo "nodelet_test: $*" >&2; failures=$((failures + 1)); }
die() { echo "nodelet_test: $*" >&2; exit 1; }
set +u
source "$ADR_WS/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
source "$repo/test/scripts/test_helpers.sh"
source "$repo/scripts/ros_evaluation.sh"
cleanup() {
  [[ -n "${manager_pid:-}" ]] && kill "$manager_pid" 2> /dev/null
  [[ -n "${stress_pid:-}" ]] && kill "$stress_pid" 2> /dev/null
  stop_private_master
  rm -rf "$work"
}

offline_rosdep_view "$work/rosdep" || die "cannot build the offline rosdep view"
declared=$(cd "$work" && timeout 60 rosrun nodelet declared_nodelets 2>&1)
for class in SimNodelet PolicyServerNodelet EvaluatorNodelet; do
  grep -qx "adr_imitation/$class" <<< "$declared" ||
    fail "declared_nodelets does not list adr_imitation/$class: $declared"
done

make_tiny_model "$work" || die "building the model: $(tail -3 "$work/tools.log")"
start_private_master "$work/roscore.log"
trap cleanup EXIT
# parameters an earlier session left on the master (a live limit, another task's model): the
# launches delete them first, or the returns below would differ from in-process
stale_parameters() {
  rosparam set /policy_server/max_action_change 0.05
  rosparam set /policy_server/model_updates_topic /elsewhere/model_updates
  rosparam set /adr_sim/max_episode_steps 7
}
stale_parameters
for mode in false true; do
  why=$(cd "$work" && ADR_EVAL_EPISODES=3 check_evaluate_launch "$work" "$mode" seed:=4200 \
    use_nodelets:=$mode) || fail "$why"
  stale_parameters
done
# same seeds, same returns and lengths (columns 4 seed, 5 return, 7 length)
paste -d, "$work/scores_false.csv" "$work/scores_true.csv" | awk -F, 'NR > 1 {
    d = $5 - $14; if (d < 0) d = -d
    if ($4 != $13 || $7 != $16 || d > 1e-9) { print "episode " $3 ": node " $5 " (" $7 \
      " steps), nodelet " $14 " (" $16 " steps)"; bad = 1 } }
  END { exit bad }' > "$work/diff.txt" || fail "the modes differ: $(cat "$work/diff.txt")"

# compares two evaluator CSVs episode by episode: same seeds and lengths, returns to 1e-9
same_returns() {
  paste -d, "$1" "$2" | awk -F, 'NR > 1 {
      d = $5 - $14; if (d < 0) d = -d
      if ($4 != $13 || $7 != $16 || d > 1e-9) { print "episode " $3 ": " $5 " (" $7 \
        " steps) against " $14 " (" $16 " steps)"; bad = 1 } }
    END { exit bad }'
}

# two sources composed by the server's data-spec input, node against nodelet
mkdir -p "$work/two"
cp "$work/demo.bag" "$work/logs.bag" "$work/two/"
(cd "$work/two" && rosrun adr_imitation adr_train --demo-bags demo.bag --suboptimal-bags logs.bag \
  --data-spec "$repo/test/scripts/two_source_spec.yaml" --preset quick --output model.adr) \
  > "$work/two/tools.log" 2>&1 || fail "training the two-source model: $(tail -5 "$work/two/tools.log")"
for mode in false true; do
  why=$(cd "$work" && ADR_EVAL_EPISODES=3 check_evaluate_launch "$work/two" "$mode" seed:=4200 \
    use_nodelets:=$mode) || fail "two sources: $why"
done
same_returns "$work/two/scores_false.csv" "$work/two/scores_true.csv" > "$work/diff.txt" ||
  fail "two sources: the modes differ: $(cat "$work/diff.txt")"
for pattern in "could not compose" "jumped forward"; do
  found=$(grep -rh "$pattern" "$ROS_HOME/log" 2> /dev/null | head -3)
  [[ -z "$found" ]] || fail "the lockstep evaluations logged '$pattern': $found"
done

# the server as serve.launch starts it (its template: Action and command for each observation)
# answering evaluate.launch's simulator, twice; and the same seeds in-process
rosparam set /use_sim_time true
for run in 1 2; do
  (cd "$work" && exec timeout 300 roslaunch --wait adr_imitation serve.launch \
    model:="$work/model.adr" > "$work/template_serve_$run.log" 2>&1) &
  serve_pid=$!
  why=$(cd "$work" && ADR_EVAL_EPISODES=3 check_evaluate_launch "$work" "template_$run" \
    seed:=4200 policy_server:=false) || fail "evaluate.launch with serve.launch: $why"
  kill -INT "$serve_pid" 2> /dev/null
  wait "$serve_pid" 2> /dev/null
done
same_returns "$work/scores_template_1.csv" "$work/scores_template_2.csv" > "$work/diff.txt" ||
  fail "two identical runs with the server's template differ: $(cat "$work/diff.txt")"
same_returns "$work/scores_false.csv" "$work/scores_template_1.csv" > "$work/diff.txt" ||
  fail "the template's server and evaluate.launch's own differ: $(cat "$work/diff.txt")"
rosrun adr_imitation adr_evaluate --task pendulum --episodes 3 --seed 4200 \
  --csv "$work/in_process.csv" "$work/model.adr" > "$work/in_process.log" 2>&1 ||
  fail "adr_evaluate: $(tail -3 "$work/in_process.log")"
awk -F, 'NR == FNR { if (FNR > 1) ros[$4] = $5; next }
  FNR == 1 { for (i = 1; i <= NF; i++) { if ($i == "seed") s = i; if ($i == "return") r = i } next }
  { n++; d = ros[$s] - $r; if (d < 0) d = -d
    if (!($s in ros) || d > 1e-6) { print "seed " $s ": ROS " ros[$s] ", in-process " $r; bad = 1 } }
  END { if (n != 3) { print n " in-process episodes"; bad = 1 } exit bad }' \
  "$work/scores_template_1.csv" "$work/in_process.csv" > "$work/diff.txt" ||
  fail "ROS and in-process returns differ: $(cat "$work/diff.txt")"

# into a manager that was there before (a driver's), by name, with every core busy. The
# simulator runs episodes without end; /use_sim_time is set first (read once, at start)
soak="${ADR_NODELET_SOAK:-60}"
(cd "$work" && exec rosrun nodelet nodelet manager __name:=driver_manager > "$work/manager.log" 2>&1) &
manager_pid=$!
(cd "$work" && exec timeout $((soak + 120)) roslaunch --wait adr_imitation serve.launch \
  model:="$work/model.adr" sim:=true use_nodelets:=true manager:=/driver_manager \
  > "$work/serve.log" 2>&1) &
launch_pid=$!
timeout 60 rostopic echo -n 1 /adr/episode_result > /dev/null 2>&1 ||
  fail "no closed loop in the driver's manager: $(tail -20 "$work/serve.log") $(tail -5 "$work/manager.log")"
stress-ng --cpu "$(nproc)" --timeout "${soak}s" > "$work/stress.log" 2>&1 &
stress_pid=$!
wait "$stress_pid"
# still loaded, still stepping, at the end of the load
listed=$(timeout 30 rosservice call /driver_manager/list 2>&1)
for name in /adr_sim /policy_server; do
  grep -q "$name" <<< "$listed" || fail "$name was unloaded under load: $listed $(grep -i bond "$work/serve.log")"
done
timeout 60 rostopic echo -n 1 /adr/episode_result > /dev/null 2>&1 ||
  fail "no episode result after ${soak} s under load: $(tail -10 "$work/serve.log")"
grep -q "Bond broken" "$work/serve.log" "$work/manager.log" &&
  fail "a bond broke: $(grep -h "Bond broken" "$work/serve.log" "$work/manager.log")"
kill -INT "$launch_pid" 2> /dev/null
wait "$launch_pid" 2> /dev/null
# stopping the launch unloads the nodelets (no bond needed for that)
listed=$(timeout 30 rosservice call /driver_manager/list 2>&1)
grep -q "/adr_sim\|/policy_server" <<< "$listed" && fail "the nodelets stayed loaded after the launch: $listed"
((failures == 0)) || exit 1
echo "nodelet_test: 3 nodelets declared; node and nodelet modes agree on 3 episodes, with one and two sources; the template's server is deterministic and equals in-process; ${soak} s under load in an existing manager"
