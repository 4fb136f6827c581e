#!/usr/bin/env bash
# The benchmark sweep through a real Slurm: brings up a single-node cluster of its own
# (test/scripts/private_slurm.sh) whose job arrays hold at most 3 tasks, runs a tiny sweep
# (2 cells x 2 seeds) locally and through `run_benchmark.sh --slurm` (so: two arrays, 3 + 1
# tasks, and a merge job depending on both), kills one array task in the middle of its
# training, and checks:
#   - the killed cell leaves no record, the merge job (afterok) never starts, and a merge by
#     hand lists the cell as missing with its log;
#   - running the same command again submits only that cell, cancels the stale merge job, and
#     the merged rows equal the local run's (all columns but the training time);
#   - a third run submits nothing and gives the same rows; bad Slurm options are refused.
set -euo pipefail
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
# shellcheck source=../scripts/private_slurm.sh
source "$repo/test/scripts/private_slurm.sh"
work="$(mktemp -d /tmp/adr_slurm_test.XXXXXX)"
cleanup() {
  stop_private_slurm
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for log in "$work"/slurm/logs/* "$work"/cluster/log/slurmctld.log; do
    [[ -f "$log" ]] && { echo "--- $log" >&2; tail -n 15 "$log" >&2; }
  done
  exit 1
}
export ADR_SKIP_BUILD=1 ADR_BENCHMARK_ROS_CHECK=0

# two cells (ADR, BC-all) x two seeds; ADR trains for several seconds, so a kill lands inside it
sweep=(--tasks pendulum --regimes medium --demos 5 --algorithms adr:stable_exponential,bc_all
  --seeds 2 --preset quick --set vae_steps=1500 --set threads=1 --eval-episodes 2
  --suboptimal-episodes 6)
killed_cell="pendulum.medium.LfD5.adr-stable_exponential.seed1"  # cell 2, array task 2

start_private_slurm "$work/cluster" 3 || fail "the private Slurm did not start"

"$repo/scripts/run_benchmark.sh" "${sweep[@]}" --output "$work/local" > "$work/local.txt" ||
  fail "the local sweep failed"

# bad options are refused before anything is submitted
if "$repo/scripts/run_benchmark.sh" --slurm --cpus-per-task 0 "${sweep[@]}" \
  --output "$work/bad" 2> "$work/bad.txt"; then fail "--cpus-per-task 0 was accepted"; fi
grep -qx "slurm_benchmark: --cpus-per-task needs a count >= 1, got '0'" "$work/bad.txt" ||
  fail "unexpected message for --cpus-per-task 0: $(cat "$work/bad.txt")"

slurm_run=("$repo/scripts/run_benchmark.sh" --slurm --partition adrtest --time 10:00
  --cpus-per-task 1 --max-parallel 1 --sbatch-arg=--job-name=adr_test "${sweep[@]}"
  --output "$work/slurm")
"${slurm_run[@]}" > "$work/first.txt" || fail "the first submission failed"
grep -q "4 cells, 0 with a result, 4 submitted" "$work/first.txt" ||
  fail "first submission: $(cat "$work/first.txt")"
read -r -a jobs < "$work/slurm/slurm/jobs"
((${#jobs[@]} == 3)) || fail "expected two arrays and a merge job, got: ${jobs[*]}"
array="${jobs[0]}" merge="${jobs[2]}"

# kill array task 2 while it trains: it has started (its log has the header) and has no record
log="$work/slurm/logs/$killed_cell.log"
for ((i = 0; i < 1200; ++i)); do
  [[ "$(squeue -h -j "${array}_2" -o %T 2> /dev/null)" == RUNNING && -s "$log" ]] && break
  sleep 0.1
done
[[ -s "$log" ]] || fail "array task 2 never started"
sleep 1
[[ -f "$work/slurm/cells/$killed_cell.record" ]] && fail "cell 2 finished before the kill"
scancel --signal=KILL "${array}_2"
cells_queued() { squeue -h -r -j "${jobs[0]},${jobs[1]}" 2> /dev/null || true; }
for ((i = 0; i < 1200; ++i)); do
  [[ -z "$(cells_queued)" ]] && break
  sleep 0.1
done
[[ -z "$(cells_queued)" ]] || fail "the arrays did not end"
[[ -f "$work/slurm/cells/$killed_cell.record" ]] && fail "the killed cell left a record"
records=$(ls "$work/slurm/cells" | grep -c '\.record$' || true)
((records == 3)) || fail "$records records after the kill, expected 3"
for ((i = 0; i < 100; ++i)); do
  reason="$(squeue -h -j "$merge" -o %r 2> /dev/null || true)"
  [[ "$reason" == DependencyNeverSatisfied ]] && break
  sleep 0.1
done
[[ "$reason" == DependencyNeverSatisfied ]] ||
  fail "merge job $merge: reason '$reason', expected DependencyNeverSatisfied (afterok)"

# a merge by hand reports the killed cell with its log, and fails (3: cells missing)
status=0
"$work/slurm/slurm/sweep.sh" merge > "$work/hand_merge.txt" 2>&1 || status=$?
((status == 3)) || fail "the merge with a missing cell exited $status, expected 3"
grep -qF "| $killed_cell | missing |  | $log |" "$work/slurm/results.md" ||
  fail "results.md does not list the killed cell with its log"
grep -qF "pendulum,medium,5,adr:stable_exponential,1,nan,nan,nan,nan,missing,$log" \
  "$work/slurm/results.csv" || fail "results.csv does not list the killed cell as missing"

# resume: only the killed cell runs again, and the stale merge job is replaced
"${slurm_run[@]}" --wait > "$work/second.txt" 2>&1 || fail "the resumed sweep failed"
grep -q "cancelled merge job $merge" "$work/second.txt" ||
  fail "the stale merge job was not cancelled: $(cat "$work/second.txt")"
grep -q "4 cells, 3 with a result, 1 submitted" "$work/second.txt" ||
  fail "resume: $(cat "$work/second.txt")"
grep -q "ended with status 0" "$work/second.txt" || fail "resume: $(cat "$work/second.txt")"
attempts=$(grep -c '^== cell 2 ' "$log")
((attempts == 2)) || fail "the killed cell's log shows $attempts attempts, expected 2"

# the merged rows equal the local run's, all but train_seconds (column 9)
rows() { awk -F, -v OFS=, '{ $9 = ""; print }' "$1/results.csv"; }
ok=$(awk -F, 'NR > 1 && $10 == "ok"' "$work/slurm/results.csv" | wc -l)
((ok == 4)) || fail "the merged table has $ok scored rows, expected 4"
diff <(rows "$work/local") <(rows "$work/slurm") > "$work/diff.txt" ||
  fail "Slurm and local rows differ: $(cat "$work/diff.txt")"
cmp -s <(sed 1d "$work/local/metrics.csv") <(sed 1d "$work/slurm/metrics.csv") ||
  fail "Slurm and local loss histories differ"
[[ -s "$work/slurm/pendulum.png" && -s "$work/slurm/pendulum_learning_curves.png" ]] ||
  fail "the merge job drew no charts"

# a complete sweep: nothing is submitted, the merge alone gives the same rows
"${slurm_run[@]}" --wait > "$work/third.txt" 2>&1 || fail "the third run failed"
grep -q "4 cells, 4 with a result, 0 submitted" "$work/third.txt" ||
  fail "third run: $(cat "$work/third.txt")"
diff <(rows "$work/local") <(rows "$work/slurm") > /dev/null || fail "the third merge differs"
echo "slurm sweep test passed"
