#!/usr/bin/env bash
# The benchmark command on a tiny configuration (scripts/run_benchmark.sh): two tasks, two
# regimes, two algorithms, two seeds. Asserts one results.csv row per training with a finite
# score, a table row per (task, regime, demos), the loss history of every training in
# metrics.csv, the bar and learning-curve charts of each task, and that the first model's
# score through the ROS loop equals its in-process score (run_benchmark.sh fails otherwise).
set -euo pipefail
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d /tmp/adr_benchmark_test.XXXXXX)"
trap 'rm -rf "$out"' EXIT
ADR_SKIP_BUILD=1 "$repo/scripts/run_benchmark.sh" --tasks pendulum,reacher --regimes medium,replay \
  --demos 5 --seeds 2 --preset quick --algorithms adr:stable_exponential,bc_all \
  --eval-episodes 2 --suboptimal-episodes 6 --output "$out" > "$out/log.txt"
fail() { echo "FAIL: $*" >&2; exit 1; }
rows=$(awk -F, 'NR > 1 && $7 != "nan" && $7 != "" { n++ } END { print n + 0 }' "$out/results.csv")
((rows == 16)) || fail "results.csv has $rows scored trainings, expected 16"
# the score table (up to its first blank line), then the weight diagnostic: one row per cell of
# the weighting algorithm (bc_all has no weights), then the training time per algorithm
scores=$(awk '/^$/ && n { exit } /^\| (pendulum|reacher) \| (medium|replay) \| LfD\(5\) \|/ { n++ } END { print n + 0 }' \
  "$out/results.md")
((scores == 4)) || fail "results.md's score table has $scores rows, expected 4"
shares=$(grep -c '^| \(pendulum\|reacher\) | \(medium\|replay\) | LfD(5) | adr:stable_exponential |' \
  "$out/results.md")
((shares == 4)) || fail "results.md's weight shares have $shares rows, expected 4"
grep -q '^| adr:stable_exponential | [0-9.]* | [0-9.]* | 8 |$' "$out/results.md" ||
  fail "results.md has no training time row of the 8 ADR trainings"
grep -q '^pendulum,replay,5,adr:stable_exponential,0,weight_share,0,noisy_expert,' \
  "$out/metrics.csv" || fail "metrics.csv has no weight share of the noisy expert's episodes"
trainings=$(awk -F, 'NR > 1 && $6 == "policy" && $8 == "loss" { print $1 $2 $3 $4 $5 }' \
  "$out/metrics.csv" | sort -u | wc -l)
((trainings == 16)) || fail "metrics.csv has the policy loss of $trainings trainings, expected 16"
grep -q '^pendulum,medium,5,adr:stable_exponential,0,vae_expert,' "$out/metrics.csv" ||
  fail "metrics.csv lacks the expert density model's history"
for task in pendulum reacher; do
  for file in "$task.png" "${task}_learning_curves.png"; do
    [[ -s "$out/$file" ]] || fail "$file missing"
  done
done
# a partial sweep (a Slurm array with failed jobs): an algorithm without any score on a task
# is left out of that task's chart instead of leaving the chart empty
mkdir -p "$out/partial"
awk -F, -v OFS=, 'NR > 1 && $1 == "reacher" && $4 == "bc_all" { $7 = "nan"; $10 = "missing" } 1' \
  "$out/results.csv" > "$out/partial/results.csv"
cp "$out/metrics.csv" "$out/partial/"
"$repo/scripts/benchmark_charts.sh" "$out/partial" > "$out/partial/log.txt" 2>&1 ||
  fail "benchmark_charts.sh failed on a partial sweep: $(tail -3 "$out/partial/log.txt")"
[[ -s "$out/partial/reacher.png" ]] || fail "reacher.png of a partial sweep is empty"
grep -q '^ROS loop vs in-process, pendulum (first training, 2 episodes): ' "$out/log.txt" ||
  fail "the ROS-loop check of the first model did not run"
[[ -s "$out/ros_check.adr" ]] || fail "the first model was not saved"
usage="$("${ADR_WS:-$repo/.ws}/devel/lib/adr_imitation/adr_benchmark" --help)"
[[ "$usage" == "usage: adr_benchmark"* ]] || fail "adr_benchmark --help prints no usage"
echo "benchmark test passed"
