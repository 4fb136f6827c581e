#!/usr/bin/env bash
# Shared steps of the shell tests. Source it after a workspace (or install space) is sourced.
#   make_tiny_model DIR   pendulum bags from `collect` (DIR/demo.bag: 2 expert episodes,
#                         DIR/logs.bag: 3 mixture episodes, 100 steps each) and a model trained
#                         on them with the quick preset (DIR/model.adr), all through rosrun;
#                         the tools' output goes to DIR/tools.log. Non-zero when a tool fails.
#   check_executables_help   `rosrun adr_imitation X --help` for every installed executable
#                         (ADR_EXECUTABLES): exit 0 and a usage text, no find loop; prints the
#                         first failure and returns 1
#   check_evaluate_launch DIR LABEL [ARGS...]  evaluate.launch on DIR/model.adr (pendulum,
#                         ADR_EVAL_EPISODES episodes, default 2; ARGS added) with a running
#                         master: exit 0, a CSV of one row per episode (DIR/scores_LABEL.csv),
#                         no "REQUIRED process" banner, no find loop; prints the failure and
#                         returns 1
#   offline_rosdep_view DIR  a rosdep view built offline from the repository's rule file only
#                         (an empty distribution index), in DIR; exports ROSDEP_SOURCE_PATH,
#                         ROS_HOME and ROSDISTRO_INDEX_URL. What `rosdep init && rosdep update`
#                         leaves on a robot's machine, without the network.

make_tiny_model() {
  local dir="$1"
  (cd "$dir" &&
    rosrun adr_imitation collect --task pendulum --behaviour expert --episodes 2 --seed 0 \
      --max-episode-steps 100 --no-tf --output demo.bag &&
    rosrun adr_imitation collect --task pendulum --behaviour mixture --episodes 3 --seed 50 \
      --max-episode-steps 100 --no-tf --output logs.bag &&
    rosrun adr_imitation adr_train --demo-bags demo.bag --suboptimal-bags logs.bag \
      --preset quick --output model.adr) > "$dir/tools.log" 2>&1
}

offline_rosdep_view() {
  local dir="$1" repo
  repo="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
  mkdir -p "$dir/sources"
  echo "yaml file://$repo/rosdep/adr_imitation.yaml" > "$dir/sources/50-adr_imitation.list"
  printf '%%YAML 1.1\n---\ndistributions: {}\ntype: index\nversion: 4\n' > "$dir/index-v4.yaml"
  export ROSDEP_SOURCE_PATH="$dir/sources" ROS_HOME="$dir/home"
  export ROSDISTRO_INDEX_URL="file://$dir/index-v4.yaml"
  /usr/bin/python3 /usr/bin/rosdep update > "$dir/update.log" 2>&1 || { cat "$dir/update.log" >&2; return 1; }
}

ADR_EXECUTABLES=(sim_node policy_server_node trainer_node evaluator_node pipeline_node collect
  adr_train adr_evaluate adr_benchmark adr_synthetic_table sim_reference_returns
  adr_core_benchmark training_threads_benchmark adr_ingest_benchmark serve_benchmark
  serve_latency_benchmark sim_benchmark sim_responder nodelet_benchmark)

check_executables_help() {
  local executable out
  for executable in "${ADR_EXECUTABLES[@]}"; do
    out=$(rosrun adr_imitation "$executable" --help 2>&1) ||
      { echo "rosrun $executable --help: $out"; return 1; }
    grep -qi "usage" <<< "$out" || { echo "rosrun $executable --help printed no usage: $out"; return 1; }
    case "$out" in *"loop detected"*) echo "rosrun $executable: $out"; return 1 ;; esac
  done
}

check_evaluate_launch() {
  local dir="$1" label="$2"
  shift 2
  local log="$dir/evaluate_$label.log" csv="$dir/scores_$label.csv"
  local episodes="${ADR_EVAL_EPISODES:-2}"
  timeout 300 roslaunch --wait adr_imitation evaluate.launch model:="$dir/model.adr" \
    task:=pendulum episodes:="$episodes" output:="$csv" "$@" > "$log" 2>&1 ||
    { echo "evaluate.launch $*: $(tail -20 "$log")"; return 1; }
  [[ -f "$csv" && $(wc -l < "$csv") -eq $((episodes + 1)) ]] ||
    { echo "evaluate.launch $* wrote: $(cat "$csv" 2>&1) $(tail -20 "$log")"; return 1; }
  # a successful evaluation ends the launch cleanly, without roslaunch's required-node banner
  if grep -q "REQUIRED process" "$log"; then
    echo "evaluate.launch $* ended with: $(grep -A2 'REQUIRED' "$log")"
    return 1
  fi
  if grep -q "loop detected" "$log"; then
    echo "roslaunch: find loop: $(grep 'loop' "$log")"
    return 1
  fi
}
