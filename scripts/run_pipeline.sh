#!/usr/bin/env bash
# The whole product on one task, the way a robotics engineer uses it:
#   1. collect  demonstration and suboptimal rosbags from the simulator with scripted behaviours
#   2. train    ADR and the baselines from the bags (adr_train, no roscore), several seeds
#   3. evaluate every model in closed loop THROUGH ROS: sim_node (lockstep, sim time) +
#               policy_server_node + evaluator_node (launch/evaluate.launch), on a private master
#   4. report   the score table (Markdown + CSV) and PNG plots (gnuplot), and check that one model's
#               ROS-loop score equals its in-process score on the same seeds (to 1e-3, as the
#               benchmark's check)
# Settings (environment variables, defaults in brackets):
#   ADR_TASK [pendulum]  ADR_DEMOS [5]  ADR_SUBOPTIMAL [40]  ADR_SUBOPTIMAL_BEHAVIOUR [mixture]
#   ADR_SEEDS [3]  ADR_EPISODES [10]  ADR_PRESET [default]
#   ADR_ALGORITHMS ["adr_no_ade bc_demo bc_all bc_top"] (algorithm[:weight_mode]; without a
#   mode the trainer's default weight mode)
#   ADR_OUTPUT [<repo>/output/<task>]  ADR_TRAIN_ARGS [""] (extra adr_train arguments, e.g.
#   "--set policy_steps=3000")
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
source "$repo/scripts/setup.sh"
source "$repo/scripts/ros_evaluation.sh"
set -u

task="${ADR_TASK:-pendulum}"
demos="${ADR_DEMOS:-5}"
suboptimal="${ADR_SUBOPTIMAL:-40}"
suboptimal_behaviour="${ADR_SUBOPTIMAL_BEHAVIOUR:-mixture}"
seeds="${ADR_SEEDS:-3}"
episodes="${ADR_EPISODES:-10}"
preset="${ADR_PRESET:-default}"
algorithms="${ADR_ALGORITHMS:-adr_no_ade bc_demo bc_all bc_top}"
out="${ADR_OUTPUT:-$repo/output/$task}"
read -r -a train_args <<< "${ADR_TRAIN_ARGS:-}"
bin="$ADR_WS/devel/lib/adr_imitation"
eval_seed=900000
mkdir -p "$out/bags" "$out/models" "$out/eval"
log() { printf '\n== %s\n' "$*"; }

log "1/4 collect: $demos noisy-expert demonstrations, $suboptimal $suboptimal_behaviour episodes ($task)"
"$bin/collect" --task "$task" --behaviour noisy_expert --episodes "$demos" --seed 1 \
  --output "$out/bags/demo.bag" | tail -n 2
"$bin/collect" --task "$task" --behaviour "$suboptimal_behaviour" --episodes "$suboptimal" \
  --seed 50001 --output "$out/bags/suboptimal.bag" | tail -n 2

# a task that publishes like a real robot trains from its standard topics, with its data spec
spec_args=()
robot_spec="$(robot_data_spec "$task")"
[[ -n "$robot_spec" ]] && spec_args=(--data-spec "$robot_spec")

log "2/4 train: $(echo "$algorithms" | wc -w) algorithms x $seeds seeds, preset $preset"
for algorithm in $algorithms; do
  name="${algorithm/:/_}"
  mode_args=()
  [[ "$algorithm" == *:* ]] && mode_args=(--weight-mode "${algorithm#*:}")
  for ((seed = 0; seed < seeds; ++seed)); do
    start=$(date +%s%N)
    "$bin/adr_train" --demo-bags "$out/bags/demo.bag" --suboptimal-bags "$out/bags/suboptimal.bag" \
      --preset "$preset" --algorithm "${algorithm%%:*}" "${mode_args[@]}" "${spec_args[@]}" \
      "${train_args[@]}" --seed "$seed" \
      --output "$out/models/${name}_seed$seed.adr" --progress none --quiet > "$out/models/${name}_seed$seed.log"
    awk -v a="$algorithm" -v s="$seed" -v t0="$start" -v t1="$(date +%s%N)" \
      'BEGIN { printf "  %-28s seed %d  trained in %5.1f s\n", a, s, (t1 - t0) / 1e9 }'
  done
done

log "3/4 evaluate through ROS: $episodes episodes per model (seeds $eval_seed...)"
start_private_master "$out/eval/roscore.log"
for model in "$out"/models/*.adr; do
  name="$(basename "$model" .adr)"
  evaluate_through_ros "$model" "$task" "$episodes" "$eval_seed" "$name" "$out/eval/$name.csv" \
    "$out/eval/$name.log" || exit 1
  awk -F, 'NR > 1 { s += $6; n++ } END { printf "  %-36s score %7.1f (%d episodes)\n", name, s / n, n }' \
    name="$name" "$out/eval/$name.csv"
done

log "4/4 report"
first_model="$(ls "$out"/models/*.adr | head -n 1)"
first_name="$(basename "$first_model" .adr)"
ros_csv="$out/eval/$first_name.csv"
# the same model in-process on the same task, episodes and seeds, its episodes written like the
# evaluator's (outside eval/, whose CSVs make the score table): both scores are the same mean
# (mean_score) of rows of the same format, not a mean against a rounded printout
mkdir -p "$out/inprocess"
inprocess_csv="$out/inprocess/$first_name.csv"
"$bin/adr_evaluate" --task "$task" --episodes "$episodes" --seed "$eval_seed" \
  --csv "$inprocess_csv" "$first_model" > "$out/inprocess/$first_name.log" ||
  { tail -n 5 "$out/inprocess/$first_name.log" >&2; exit 1; }
seeds_of() { awk -F, 'NR > 1 { printf "%s%s", (NR > 2 ? " " : ""), $4 }' "$1"; }
ros_seeds="$(seeds_of "$ros_csv")"
inprocess_seeds="$(seeds_of "$inprocess_csv")"
if [[ "$ros_seeds" != "$inprocess_seeds" ]]; then
  echo "pipeline: the ROS loop ran the episode seeds [$ros_seeds], in-process [$inprocess_seeds]" >&2
  exit 1
fi
ros_score=$(mean_score "$ros_csv")
inprocess_score=$(mean_score "$inprocess_csv")
echo "  ROS loop vs in-process, $first_name (seeds $ros_seeds): $ros_score vs $inprocess_score"
# the tolerance of the benchmark's own check (scripts/run_benchmark.sh)
if ! scores_agree "$ros_score" "$inprocess_score" 1e-3; then
  echo "pipeline: the ROS-loop score and the in-process score of the same model disagree" >&2
  exit 1
fi
"$repo/scripts/report_scores.sh" "$out" "$task" "$demos" "$suboptimal" "$suboptimal_behaviour" "$episodes"
