#!/usr/bin/env bash
# The benchmark table: every built-in task x data regime (medium, replay, medium_expert, and
# each with imperfect demonstrations) x
# LfD(1)/LfD(5), every algorithm (ADR in each weight mode, ADR without ADE, BC-demo, BC-all,
# BC-top) for several training seeds, evaluated in closed loop in-process (adr_benchmark: the
# same environment code as sim_node). Writes OUT/results.csv, OUT/results.md, OUT/metrics.csv
# (loss histories), per task a PNG bar chart with error bars (OUT/<task>.png) and learning
# curves (OUT/<task>_learning_curves.png). Arguments are passed to adr_benchmark, e.g.
#   scripts/run_benchmark.sh --seeds 3 --preset default --output output/benchmark
# Then the first training's model (first task, seed 0) is evaluated again through the full ROS
# loop (evaluate.launch: sim_node in lockstep, policy_server_node, evaluator_node) on the same
# episode seeds, and the run fails unless its score equals the in-process one in results.csv.
# ADR_BENCHMARK_ROS_CHECK=0 skips that check.
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
# measured builds: their own workspace, compiled for this machine's CPU (-march=native)
export ADR_WS="${ADR_WS:-$repo/.ws_native}"
export ADR_CATKIN_ARGS="${ADR_CATKIN_ARGS:-} -Dadr_imitation_NATIVE_ARCH=ON"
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

# one chart per task: clusters = (regime, demos), bars = algorithms
for task in $(awk -F, 'NR > 1 { print $1 }' "$out/results.csv" | sort -u); do
  awk -F, -v task="$task" 'NR > 1 && $1 == task {
      key = $2 " LfD(" $3 ")"; cell = key SUBSEP $4
      n[cell]++; s[cell] += $7; ss[cell] += $7 * $7
      if (!(key in kseen)) { kseen[key] = 1; keys[++nk] = key }
      if (!($4 in aseen)) { aseen[$4] = 1; algs[++na] = $4 }
    }
    END {
      printf "group"; for (j = 1; j <= na; j++) printf "\t%s\t%s-std", algs[j], algs[j]; printf "\n"
      for (i = 1; i <= nk; i++) {
        printf "\"%s\"", keys[i]
        for (j = 1; j <= na; j++) {
          c = keys[i] SUBSEP algs[j]; m = s[c] / n[c]; v = ss[c] / n[c] - m * m; if (v < 0) v = 0
          printf "\t%.2f\t%.2f", m, sqrt(v)
        }
        printf "\n"
      }
    }' "$out/results.csv" > "$out/$task.dat"
  columns=$(head -n 1 "$out/$task.dat" | awk -F'\t' '{ print (NF - 1) / 2 }')
  gnuplot <<GNUPLOT
set terminal pngcairo size 1200,550 noenhanced
set output "$out/$task.png"
set title "$task: normalised score of the final policy, mean +- std over training seeds"
set style data histogram
set style histogram errorbars gap 2 lw 1
set style fill solid 0.7 border -1
set datafile separator "\t"
set key outside right top
set grid ytics
set yrange [*:120]
set ylabel "normalised score"
plot for [k=1:$columns] "$out/$task.dat" using 2*k:2*k+1:xtic(1) title columnhead(2*k)
GNUPLOT
done
# learning curves from metrics.csv: per task one panel per (regime, demos), one curve per
# algorithm (the policy regression loss of training seed 0)
rm -rf "$out/curves" && mkdir -p "$out/curves"
awk -F, 'NR > 1 && $5 == 0 && $6 == "policy" && $8 == "loss" {
    print $7, $9 > (dir "/" $1 "__" $2 "__" $3 "__" $4 ".dat")
  }' dir="$out/curves" "$out/metrics.csv"
for task in $(awk -F, 'NR > 1 { print $1 }' "$out/results.csv" | sort -u); do
  cells=$(awk -F, -v task="$task" 'NR > 1 && $1 == task && !seen[$2 "__" $3]++ { print $2 "__" $3 }' \
    "$out/results.csv")
  count=$(echo "$cells" | wc -w)
  ((count > 0)) || continue
  columns=$((count < 3 ? count : 3))
  rows=$(((count + columns - 1) / columns))
  {
    echo "set terminal pngcairo size $((460 * columns)),$((340 * rows)) noenhanced"
    echo "set output \"$out/${task}_learning_curves.png\""
    echo "set multiplot layout $rows,$columns title \"$task: policy regression loss over training (seed 0)\""
    echo "set logscale y; set grid; set key top right font \",8\"; set xlabel \"policy step\""
    for cell in $cells; do
      echo "set title \"${cell%%__*} LfD(${cell##*__})\""
      plots=()
      for file in "$out/curves/${task}__${cell}__"*.dat; do
        [[ -f "$file" ]] || continue
        algorithm="${file##*__}"
        plots+=("\"$file\" using 1:2 with lines title \"${algorithm%.dat}\"")
      done
      ((${#plots[@]})) && echo "plot $(IFS=,; echo "${plots[*]}")"
    done
    echo "unset multiplot"
  } | gnuplot
done
echo "wrote $out/results.csv, $out/results.md, $out/metrics.csv and $(ls "$out"/*.png | wc -l) charts"
