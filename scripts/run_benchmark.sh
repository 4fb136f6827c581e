#!/usr/bin/env bash
# The benchmark table: every built-in task x data regime (medium, replay, medium_expert, and
# each with imperfect demonstrations) x
# LfD(1)/LfD(5), every algorithm (ADR in each weight mode, ADR without ADE, BC-demo, BC-all,
# BC-top, DWBC) for several training seeds, evaluated in closed loop in-process (adr_benchmark: the
# same environment code as sim_node). Writes OUT/results.csv, OUT/results.md, OUT/metrics.csv
# (loss histories), per task a PNG bar chart with error bars (OUT/<task>.png) and learning
# curves (OUT/<task>_learning_curves.png). Arguments are passed to adr_benchmark, e.g.
#   scripts/run_benchmark.sh --seeds 3 --preset default --output output/benchmark
# Then the first training's model (first task, seed 0) is evaluated again through the full ROS
# loop (evaluate.launch: sim_node in lockstep, policy_server_node, evaluator_node) on the same
# episode seeds, and the run fails unless its score equals the in-process one in results.csv.
# ADR_BENCHMARK_ROS_CHECK=0 skips that check.
#
# The run is resumable: every training writes its own record (OUT/cells/), and running the same
# command again runs only the cells without one (adr_benchmark --help).
#   scripts/run_benchmark.sh --slurm [--partition P] [--time T] [--cpus-per-task N] ...
# runs the same cells as a Slurm job array instead (scripts/slurm_benchmark.sh, docs/cluster.md).
# --portable uses the portable build (.ws) instead of the native one (.ws_native).
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
for arg in "$@"; do
  [[ "$arg" == --slurm ]] && exec "$repo/scripts/slurm_benchmark.sh" "$@"
done
# measured builds: their own workspace, compiled for this machine's CPU (-march=native);
# --portable: the default build (.ws), as a Slurm sweep uses, for rows identical to its rows
portable=0
args=()
for arg in "$@"; do
  if [[ "$arg" == --portable ]]; then portable=1; else args+=("$arg"); fi
done
set -- "${args[@]}"
if ((portable)); then
  export ADR_WS="${ADR_WS:-$repo/.ws}"
else
  export ADR_WS="${ADR_WS:-$repo/.ws_native}"
  export ADR_CATKIN_ARGS="${ADR_CATKIN_ARGS:-} -Dadr_imitation_NATIVE_ARCH=ON"
fi
source "$repo/scripts/setup.sh"
source "$repo/scripts/ros_evaluation.sh"
set -u
out="$repo/output/benchmark"
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  [[ "${args[$i]}" == "--output" ]] && out="${args[$((i + 1))]}"
done
ros_check="${ADR_BENCHMARK_ROS_CHECK:-1}"
check_args=()
((ros_check)) && check_args=(--save-first-model "$out/ros_check.adr")
"$ADR_WS/devel/lib/adr_imitation/adr_benchmark" --output "$out" "${check_args[@]}" "$@"

if ((ros_check)); then
  read_check() { awk -v key="$1" '$1 == key { print $2 }' "$out/ros_check.adr.txt"; }
  check_task="$(read_check task)"
  check_episodes="$(read_check episodes)"
  check_seed="$(read_check first_seed)"
  inprocess_score="$(read_check normalized_score)"
  start_private_master "$out/ros_check_roscore.log"
  evaluate_through_ros "$out/ros_check.adr" "$check_task" "$check_episodes" "$check_seed" \
    ros_check "$out/ros_check.csv" "$out/ros_check.log" || exit 1
  stop_private_master
  ros_score=$(mean_score "$out/ros_check.csv")
  echo "ROS loop vs in-process, $check_task (first training, $check_episodes episodes):" \
    "$ros_score vs $inprocess_score"
  if ! scores_agree "$ros_score" "$inprocess_score" 1e-3; then
    echo "benchmark: the ROS-loop score and the in-process score of the same model disagree" >&2
    exit 1
  fi
fi

"$repo/scripts/benchmark_charts.sh" "$out"
echo "wrote $out/results.csv, $out/results.md and $out/metrics.csv"
