#!/usr/bin/env bash
# Closed-loop evaluation through ROS, shared by run_pipeline.sh and run_benchmark.sh. Source it
# after scripts/setup.sh:
#   start_private_master LOG     roscore on a random port (ROS_MASTER_URI exported), stopped on
#                                exit or by stop_private_master
#   evaluate_through_ros MODEL TASK EPISODES SEED LABEL CSV LOG
#                                evaluate.launch (sim_node lockstep, policy_server_node,
#                                evaluator_node); on failure prints the log's tail, returns 1
#   mean_score CSV               mean normalised score of the evaluator's CSV (%.6f)
#   scores_agree A B TOLERANCE   true when |A - B| < TOLERANCE

start_private_master() {
  local port=$((20000 + RANDOM % 20000))
  export ROS_MASTER_URI="http://localhost:$port"
  roscore -p "$port" > "$1" 2>&1 &
  private_master_pid=$!
  trap stop_private_master EXIT
  for _ in $(seq 100); do rosparam list > /dev/null 2>&1 && break; sleep 0.1; done
}

stop_private_master() {
  [[ -n "${private_master_pid:-}" ]] || return 0
  kill "$private_master_pid" 2>/dev/null || true
  wait "$private_master_pid" 2>/dev/null || true
  private_master_pid=""
}

# The task YAML of a built-in task name or a path.
task_yaml() {
  if [[ -f "$1" ]]; then echo "$1"; else echo "${ADR_TASKS_DIR:-$ADR_WS/devel/share/adr_imitation/tasks}/$1/task.yaml"; fi
}

# A task that publishes like a real robot (a `robot:` block): its shipped data spec (the
# absolute path) and its command topic; "" for the other tasks.
robot_data_spec() {
  local yaml spec
  yaml="$(task_yaml "$1")"
  spec="$(sed -n 's/^  data_spec: *\([^ #]*\).*/\1/p' "$yaml")"
  [[ -z "$spec" ]] && return 0
  [[ "$spec" == /* ]] && echo "$spec" || echo "$(dirname "$yaml")/$spec"
}
robot_command_topic() {
  sed -n 's/^  command: *{topic: *\([^, }]*\).*/\1/p' "$(task_yaml "$1")"
}

# Extra arguments after the seventh go to roslaunch (e.g. result_subscribers:=2).
evaluate_through_ros() {
  local model="$1" task="$2" episodes="$3" seed="$4" label="$5" csv="$6" log="$7"
  shift 7
  # a robot task is driven through its own command topic, as the robot would be
  local command
  command="$(robot_command_topic "$task")"
  roslaunch --wait adr_imitation evaluate.launch model:="$model" task:="$task" \
    episodes:="$episodes" seed:="$seed" label:="$label" output:="$csv" \
    command_topic:="${command#/}" "$@" > "$log" 2>&1 ||
    { tail -n 30 "$log" >&2; return 1; }
}

mean_score() {
  awk -F, 'NR > 1 { s += $6; n++ } END { printf "%.6f", s / n }' "$1"
}

scores_agree() {
  awk -v a="$1" -v b="$2" -v tolerance="$3" 'BEGIN { d = a - b; exit !(d < tolerance && d > -tolerance) }'
}
