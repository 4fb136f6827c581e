#!/usr/bin/env bash
# Every ROS command line the README, docs/, the launch files and the config templates show, run
# against a running system (simulator, policy server, trainer node on a private master): each
# must succeed and print no error. The documented topic and service names are also extracted
# from the documents and must all be exercised here, so a new documented command needs a line.
#   ADR_WS=<workspace> test/scripts/documented_commands_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
set +u
source "$ADR_WS/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost
work=$(mktemp -d /tmp/adr_documented.XXXXXX)
export ROS_HOME="$work/ros_home"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null; done
  wait 2> /dev/null
  rm -rf "$work"
}
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

# documented names (topics and services after rostopic echo/pub, rosservice call, dynparam set)
documented=$(cat "$repo"/README.md "$repo"/docs/*.md "$repo"/launch/*.launch "$repo"/config/*.yaml |
  grep -oE "(rostopic (echo|pub)( -n 1| -1)?|rosservice call|dynparam set) /[A-Za-z0-9_/]+" |
  awk '{ print $NF }' | sort -u)
exercised=()
# runs a documented command: exit 0, no error text
check() {
  local name="$1"
  shift
  exercised+=("$name")
  local out
  if ! out=$(timeout 60 "$@" 2>&1); then
    fail "$* exited non-zero: $(tail -3 <<< "$out")"
  elif grep -qiE "error|unable to load|exception|traceback" <<< "$out"; then
    fail "$* printed an error: $(grep -iE "error|unable|exception|traceback" <<< "$out" | head -3)"
  else
    echo "ok: $*"
  fi
}

# a small system: bags and a model from the tools, then the three nodes
cd "$work"
source "$repo/test/scripts/test_helpers.sh"
make_tiny_model "$work" || fail "collect / adr_train: $(tail -3 tools.log)"
source "$repo/scripts/ros_evaluation.sh"
start_private_master "$work/roscore.log"
trap 'stop_private_master; cleanup' EXIT  # start_private_master replaced the trap
rosparam set /use_sim_time true
rosrun adr_imitation sim_node _task:=pendulum _mode:=lockstep _markers_every:=1 > sim.log 2>&1 &
pids+=($!)
rosrun adr_imitation policy_server_node _model_path:="$work/model.adr" > server.log 2>&1 &
pids+=($!)
rosrun adr_imitation trainer_node _preset:=quick _output_dir:="$work/models" > trainer.log 2>&1 &
pids+=($!)
for _ in $(seq 300); do
  rosservice list 2> /dev/null | grep -q /adr_trainer/retrain &&
    rosservice list 2> /dev/null | grep -q /policy_server/load_policy && break
  sleep 0.1
done

check /diagnostics rostopic echo -n 1 /diagnostics
check /joint_states rostopic echo -n 1 /joint_states
check /adr/sim/markers rostopic echo -n 1 /adr/sim/markers
check /adr_trainer/progress rostopic echo -n 1 /adr_trainer/progress
check /policy_server/active_model rostopic echo -n 1 /policy_server/active_model
check /policy_server/ood rostopic echo -n 1 /policy_server/ood
check /adr_sim/pause rosservice call /adr_sim/pause
check /adr_sim/unpause rosservice call /adr_sim/unpause
check /policy_server/load_policy rosservice call /policy_server/load_policy "path: '$work/model.adr'"
check /policy_server rosrun dynamic_reconfigure dynparam set /policy_server max_action_change 0.05
check /adr_trainer/cancel rosservice call /adr_trainer/cancel
check /adr_trainer/retrain rosservice call /adr_trainer/retrain \
  "{demonstration_bags: [$work/demo.bag], suboptimal_bags: [$work/logs.bag], output_path: $work/retrained.adr}"
[[ -f "$work/retrained.adr" ]] || fail "retrain wrote no model"
check /adr_trainer/model_updates rostopic echo -n 1 /adr_trainer/model_updates
# the action from a shell: result listened for first, then the goal; feedback while it runs
(timeout 120 rostopic echo -n 1 /adr_trainer/train/result > result.txt 2>&1) &
listener=$!
(timeout 120 rostopic echo -n 1 /adr_trainer/train/feedback > feedback.txt 2>&1) &
feedback=$!
sleep 2
check /adr_trainer/train/goal rostopic pub -1 /adr_trainer/train/goal adr_imitation/TrainActionGoal \
  "{goal: {demonstration_bags: [$work/demo.bag], suboptimal_bags: [$work/logs.bag], output_path: $work/action.adr, config_overrides: [vae_steps=3000]}}"
wait "$feedback" || fail "rostopic echo -n 1 /adr_trainer/train/feedback: $(tail -3 feedback.txt)"
exercised+=(/adr_trainer/train/feedback)
wait "$listener" || fail "rostopic echo -n 1 /adr_trainer/train/result: $(tail -3 result.txt)"
exercised+=(/adr_trainer/train/result)
grep -q "success: True" result.txt || fail "the action's result: $(cat result.txt)"
check /adr_trainer/train/cancel rostopic pub -1 /adr_trainer/train/cancel actionlib_msgs/GoalID "{}"
# every Python snippet of the README and docs/ (```python blocks), under Debian's python, with
# /data/ standing for a folder holding the test's bags
mkdir -p "$work/snippets/data"
cp "$work/demo.bag" "$work/logs.bag" "$work/snippets/data/"
/usr/bin/python3 - "$repo" "$work/snippets" <<'PY' || fail "cannot extract the Python snippets"
import pathlib, sys, textwrap
repo, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
count = 0
for doc in [repo / "README.md", *sorted((repo / "docs").glob("*.md"))]:
    block = None
    for line in doc.read_text().splitlines():
        if block is None and line.strip() == "```python":
            block = []
        elif block is not None and line.strip() == "```":
            count += 1
            code = textwrap.dedent("\n".join(block)).replace("/data/", str(out / "data") + "/")
            (out / f"{count:02d}_{doc.stem}.py").write_text(code + "\n")
            block = None
        elif block is not None:
            block.append(line)
PY
snippets=("$work"/snippets/*.py)
[[ -e "${snippets[0]}" ]] || fail "the documents show no Python snippet (docs/training.md has one)"
for snippet in "${snippets[@]}"; do
  [[ -e "$snippet" ]] || continue
  if ! out=$(cd "$work/snippets" && timeout 180 /usr/bin/python3 "$snippet" 2>&1); then
    fail "the Python snippet $(basename "$snippet") exited non-zero: $(tail -5 <<< "$out")"
  # actionlib's Python client may log this at ERROR for a status that reaches it while the
  # script exits; the goal itself is unaffected (the model is checked below)
  elif grep -v "Got a transition callback on a goal handle that we're not tracking" <<< "$out" |
    grep -qiE "error|traceback"; then
    fail "the Python snippet $(basename "$snippet") printed an error: $(tail -5 <<< "$out")"
  else
    echo "ok: Python snippet $(basename "$snippet"): $(tail -1 <<< "$out")"
  fi
done
[[ -f "$work/snippets/data/model.adr" ]] || fail "the action client snippet wrote no model"

check rosparam rosparam get /adr_sim/mode
check rosbag rosbag info "$work/demo.bag"

for name in $documented; do
  printf '%s\n' "${exercised[@]}" | grep -qx -- "$name" ||
    fail "the documents show a command on $name that this test does not run"
done
echo "documented_commands_test: $((${#exercised[@]})) commands, $failures failures"
exit $((failures > 0))
