#!/usr/bin/env bash
# A robot that publishes like a real one (mobile_base: /odom, /scan, /tf, /tf_static, commanded
# on /cmd_vel), used the way a robotics engineer uses it: the demonstrations are recorded with
# `rosbag record` of the robot's standard topics while a demonstrator drives it through ROS (the
# policy server serving a model cloned from five scripted-expert episodes: the "teleoperator"),
# the logged operation is `collect`'s mixture; adr_train reads only the standard topics (the
# task's data spec) and the trained default is evaluated through ROS on /cmd_vel. Asserts the
# recorded bag's receive times pair (85 % of its commands at least: under load the recorder's
# clock can stall, and two commands at one receive time count as one answer), a score far
# above random and above cloning all the data, and that the ROS-loop and in-process scores of
# the same model agree exactly.
set -euo pipefail
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
source "$repo/scripts/setup.sh" > /dev/null
source "$repo/scripts/ros_evaluation.sh"
bin="$ADR_WS/devel/lib/adr_imitation"
out="$(mktemp -d /tmp/adr_robot_topics_test.XXXXXX)"
cleanup() { stop_private_master; rm -rf "$out"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
spec="$(robot_data_spec mobile_base)"
[[ -f "$spec" ]] || fail "mobile_base has no data spec ($spec)"
[[ "$(robot_command_topic mobile_base)" == "/cmd_vel" ]] || fail "mobile_base's command is not /cmd_vel"

# the demonstrator: a behaviour clone of five scripted-expert episodes
"$bin/collect" --task mobile_base --behaviour expert --episodes 5 --seed 1 \
  --output "$out/expert.bag" > /dev/null
"$bin/adr_train" --demo-bags "$out/expert.bag" --data-spec "$spec" --algorithm bc_demo \
  --preset quick --seed 0 --output "$out/teleoperator.adr" --progress none --quiet > /dev/null

# its demonstrations through ROS, recorded as a user records them: the simulator in real time
# (at twice the wall clock), as a robot runs, so that the recorder's receive times, which place
# the header-less Twist commands, follow the clock (in lockstep a recorder's /clock lags the
# simulator by many steps under load)
start_private_master "$out/roscore.log"
rosparam set /use_sim_time true
rosbag record -O "$out/demo.bag" /odom /scan /imu /tf /tf_static /cmd_vel /adr/episode_result \
  __name:=demo_recorder > "$out/record.log" 2>&1 &
recorder=$!
for _ in $(seq 100); do rosnode list 2>/dev/null | grep -q demo_recorder && break; sleep 0.1; done
# the first episode waits for the recorder's subscription too, so that it misses no message
evaluate_through_ros "$out/teleoperator.adr" mobile_base 4 1 teleoperator "$out/teleoperator.csv" \
  "$out/teleoperator.log" result_subscribers:=2 realtime:=true real_time_factor:=2.0 ||
  fail "the demonstrator's run through ROS failed"
kill -INT "$recorder"
wait "$recorder" || true
for _ in $(seq 100); do [[ -f "$out/demo.bag" ]] && break; sleep 0.1; done
[[ -f "$out/demo.bag" ]] || fail "rosbag record wrote no bag"
demo_score=$(mean_score "$out/teleoperator.csv")
echo "demonstrator through ROS: $demo_score"

# logged operation of mixed quality, and the default trained from the standard topics only
"$bin/collect" --task mobile_base --behaviour mixture --episodes 20 --seed 50001 \
  --output "$out/logs.bag" > /dev/null
"$bin/adr_train" --demo-bags "$out/demo.bag" --suboptimal-bags "$out/logs.bag" --data-spec "$spec" \
  --report-only > "$out/report.txt" || fail "ingestion failed: $(tail -n 3 "$out/report.txt")"
# the recorded bag (the first in the report): nearly every command pairs with its observation
read -r actions pairs < <(awk '/^  actions/ { gsub(",", ""); print $2, $4; exit }' "$out/report.txt")
echo "recorded demonstrations: $actions commands, $pairs pairs"
((actions > 600 && pairs * 100 >= actions * 85)) ||
  fail "the recorded bag paired badly: $(grep -m1 '^  actions' "$out/report.txt")"
grep -q "topic /cmd_vel \[geometry_msgs/Twist\]" "$out/report.txt" || fail "no Twist actions read"
for algorithm in default bc_all; do
  args=(--algorithm "$algorithm")
  [[ "$algorithm" == default ]] && args=()
  "$bin/adr_train" --demo-bags "$out/demo.bag" --suboptimal-bags "$out/logs.bag" --data-spec "$spec" \
    "${args[@]}" --seed 0 --output "$out/$algorithm.adr" --progress none --quiet > /dev/null ||
    fail "training $algorithm failed"
  evaluate_through_ros "$out/$algorithm.adr" mobile_base 6 900000 "$algorithm" "$out/$algorithm.csv" \
    "$out/$algorithm.log" || fail "evaluating $algorithm through ROS failed"
done
default_score=$(mean_score "$out/default.csv")
all_score=$(mean_score "$out/bc_all.csv")
"$bin/adr_evaluate" --task mobile_base --episodes 6 --seed 900000 --csv "$out/inprocess.csv" \
  "$out/default.adr" > /dev/null
inprocess=$(mean_score "$out/inprocess.csv")
echo "default through ROS $default_score (in-process $inprocess), bc_all $all_score"
scores_agree "$default_score" "$inprocess" 1e-6 ||
  fail "the ROS-loop score $default_score and the in-process score $inprocess disagree"
awk -v d="$default_score" -v a="$all_score" 'BEGIN { exit !(d > 60 && d > a + 10) }' ||
  fail "the default scored $default_score (bc_all $all_score): expected > 60 and > bc_all + 10"
echo "robot topics test passed"
