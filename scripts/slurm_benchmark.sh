#!/usr/bin/env bash
# The benchmark sweep on a Slurm cluster (scripts/run_benchmark.sh --slurm ... runs this): the
# cells that have no result yet become one job array, one training + closed-loop evaluation per
# array task, each writing its own record atomically (OUT/cells/); a merge job that depends on
# the arrays (afterok) writes the same results.csv, results.md, metrics.csv and charts as a local
# run. Running the same command again resumes: cells with a complete record are skipped, so a
# pre-emption or a dead node costs only its cells.
#
#   scripts/run_benchmark.sh --slurm [Slurm options] [adr_benchmark options] --output DIR
# Slurm options (nothing cluster-specific is built in):
#   --partition NAME      partition of every job (default: the cluster's default)
#   --time LIMIT          time limit of one cell (sbatch --time; default 4:00:00)
#   --cpus-per-task N     CPUs of one cell (default 1); also its training threads unless the
#                         adr_benchmark options set threads
#   --max-parallel N      at most N cells of an array run at once (sbatch --array=...%N)
#   --merge-time LIMIT    time limit of the merge job (default 0:30:00)
#   --sbatch-arg ARG      passed to every sbatch call, repeatable (--account=..., --qos=...,
#                         --mem=4G, --constraint=...)
#   --wait                return when the merge job has ended, with its status
#   --native              build with -march=native (only when the submitting machine and
#                         every compute node have the same CPU); default: the portable build
# The workspace and DIR must be on a file system that the compute nodes see at the same paths.
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"

partition="" time_limit="4:00:00" cpus=1 max_parallel="" merge_time="0:30:00" wait=0 native=0
sbatch_extra=() bench_args=() out="" threads_set=0
while (($#)); do
  case "$1" in
    --slurm) ;;
    --partition | --time | --cpus-per-task | --max-parallel | --merge-time | --sbatch-arg)
      (($# >= 2)) || { echo "slurm_benchmark: $1 needs a value" >&2; exit 2; }
      case "$1" in
        --partition) partition="$2" ;;
        --time) time_limit="$2" ;;
        --cpus-per-task) cpus="$2" ;;
        --max-parallel) max_parallel="$2" ;;
        --merge-time) merge_time="$2" ;;
        --sbatch-arg) sbatch_extra+=("$2") ;;
      esac
      shift
      ;;
    --partition=* | --time=* | --cpus-per-task=* | --max-parallel=* | --merge-time=* | \
      --sbatch-arg=*)
      set -- "${1%%=*}" "${1#*=}" "${@:2}"
      continue
      ;;
    --wait) wait=1 ;;
    --native) native=1 ;;
    --output)
      (($# >= 2)) || { echo "slurm_benchmark: --output needs a value" >&2; exit 2; }
      out="$2"
      shift
      ;;
    --set)
      [[ "${2:-}" == threads=* ]] && threads_set=1
      bench_args+=("$1" "${2:-}")
      shift
      ;;
    --save-first-model | --list-cells | --pending | --cell | --merge)
      echo "slurm_benchmark: $1 is not available with --slurm" >&2
      exit 2
      ;;
    *) bench_args+=("$1") ;;
  esac
  shift
done
[[ -n "$out" ]] || { echo "slurm_benchmark: --output DIR is required with --slurm" >&2; exit 2; }
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] ||
  { echo "slurm_benchmark: --cpus-per-task needs a count >= 1, got '$cpus'" >&2; exit 2; }
[[ -z "$max_parallel" || "$max_parallel" =~ ^[1-9][0-9]*$ ]] ||
  { echo "slurm_benchmark: --max-parallel needs a count >= 1, got '$max_parallel'" >&2; exit 2; }
for tool in sbatch squeue scancel scontrol; do
  command -v "$tool" > /dev/null ||
    { echo "slurm_benchmark: '$tool' not found: run this on a Slurm submit host" >&2; exit 2; }
done
((threads_set)) || bench_args+=(--set "threads=$cpus")

if ((native)); then
  export ADR_WS="${ADR_WS:-$repo/.ws_native}"
  export ADR_CATKIN_ARGS="${ADR_CATKIN_ARGS:-} -Dadr_imitation_NATIVE_ARCH=ON"
fi
source "$repo/scripts/setup.sh" > /dev/null
set -u
benchmark="$ADR_WS/devel/lib/adr_imitation/adr_benchmark"
mkdir -p "$out"
out="$(cd -P "$out" && pwd)"  # the jobs run elsewhere: absolute paths
slurm_dir="$out/slurm"
mkdir -p "$slurm_dir" "$out/logs"
bench_args+=(--output "$out")

# A sweep whose jobs are still queued or running is not submitted twice. A merge job left
# pending because a cell it waited for failed (afterok never satisfied) is cancelled: the new
# submission brings its own.
if [[ -f "$slurm_dir/jobs" ]]; then
  read -r -a previous < "$slurm_dir/jobs"
  for job in "${previous[@]}"; do
    states="$(squeue -h -r -j "$job" -o '%T %r' 2> /dev/null || true)"
    [[ -n "$states" ]] || continue
    if [[ "$job" == "${previous[-1]}" && "$states" == *DependencyNeverSatisfied* ]]; then
      scancel "$job"
      echo "slurm_benchmark: cancelled merge job $job (a cell it waited for did not finish)"
    else
      echo "slurm_benchmark: job $job of this sweep is still queued or running" \
        "(squeue -j $job); wait for it or scancel it, then run this again" >&2
      exit 2
    fi
  done
fi

"$benchmark" "${bench_args[@]}" --list-cells > "$slurm_dir/cells.tsv"
total=$(wc -l < "$slurm_dir/cells.tsv")
stamp="$(date -u +%Y%m%dT%H%M%SZ)"
pending_file="$slurm_dir/pending-$stamp.txt"
"$benchmark" "${bench_args[@]}" --pending > "$pending_file"
pending=$(wc -l < "$pending_file")

# The one script every job runs: `sweep.sh cell LIST OFFSET` runs the cell on line
# OFFSET + SLURM_ARRAY_TASK_ID of LIST; `sweep.sh merge` merges and draws the charts.
{
  echo '#!/usr/bin/env bash'
  echo "# written by scripts/run_benchmark.sh --slurm on $stamp"
  echo 'set -uo pipefail'
  printf 'benchmark=%q\n' "$benchmark"
  printf 'charts=%q\n' "$repo/scripts/benchmark_charts.sh"
  printf 'out=%q\n' "$out"
  printf 'args=('
  printf ' %q' "${bench_args[@]}"
  printf ' )\n'
  cat << 'SCRIPT'
if [[ "$1" == cell ]]; then
  line=$(($3 + SLURM_ARRAY_TASK_ID + 1))
  index=$(sed -n "${line}p" "$2")
  [[ -n "$index" ]] || { echo "no cell on line $line of $2" >&2; exit 2; }
  id=$(awk -F'\t' -v index_="$index" '$1 == index_ { print $2 }' "$out/slurm/cells.tsv")
  log="$out/logs/$id.log"
  echo "== cell $index ($id): job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} on $(hostname)," \
    "$(date -u +%FT%TZ)" >> "$log"
  "$benchmark" "${args[@]}" --cell "$index" >> "$log" 2>&1
  status=$?
  echo "== exit status $status" >> "$log"
  exit "$status"
fi
"$benchmark" "${args[@]}" --merge
status=$?
if ((status == 0 || status == 3)); then
  "$charts" "$out" || status=$((status == 0 ? 4 : status))
fi
echo "$status" > "$out/slurm/merge.status"
exit "$status"
SCRIPT
} > "$slurm_dir/sweep.sh"
chmod +x "$slurm_dir/sweep.sh"

common=()
[[ -n "$partition" ]] && common+=(--partition "$partition")
common+=("${sbatch_extra[@]}")
max_array=$(scontrol show config 2> /dev/null | awk '$1 == "MaxArraySize" { print $3 }')
max_array=${max_array:-1001}

arrays=()
offset=0
while ((offset < pending)); do
  count=$((pending - offset < max_array ? pending - offset : max_array))
  spec="0-$((count - 1))${max_parallel:+%$max_parallel}"
  job=$(sbatch --parsable --job-name adr_sweep_cells --array "$spec" --cpus-per-task "$cpus" \
    --time "$time_limit" --output "$out/logs/slurm-%A_%a.out" "${common[@]}" \
    "$slurm_dir/sweep.sh" cell "$pending_file" "$offset")
  arrays+=("${job%%;*}")
  offset=$((offset + count))
done
dependency=()
((${#arrays[@]})) && dependency=(--dependency "afterok:$(IFS=:; echo "${arrays[*]}")")
rm -f "$slurm_dir/merge.status"
merge_job=$(sbatch --parsable --job-name adr_sweep_merge "${dependency[@]}" --cpus-per-task 1 \
  --time "$merge_time" --output "$out/logs/merge-%j.out" "${common[@]}" "$slurm_dir/sweep.sh" merge)
merge_job="${merge_job%%;*}"
echo "${arrays[*]} $merge_job" | sed 's/^ //' > "$slurm_dir/jobs"
echo "slurm_benchmark: $total cells, $((total - pending)) with a result, $pending submitted" \
  "(job arrays: ${arrays[*]:-none}; merge job $merge_job, log $out/logs/merge-$merge_job.out)"
echo "slurm_benchmark: results in $out (results.csv, results.md, metrics.csv, charts);" \
  "run the same command again to resume after a failure"
((wait)) || exit 0

# --wait: until the merge job has left the queue, or can never start
while true; do
  state="$(squeue -h -j "$merge_job" -o '%T %r' 2> /dev/null || true)"
  [[ -z "$state" ]] && break
  if [[ "$state" == *DependencyNeverSatisfied* ]]; then
    echo "slurm_benchmark: a cell did not finish, so merge job $merge_job cannot start; see" \
      "$out/logs, then run the same command again to resume" >&2
    exit 1
  fi
  sleep 2
done
[[ -f "$slurm_dir/merge.status" ]] ||
  { echo "slurm_benchmark: merge job $merge_job ended without a status (see its log)" >&2; exit 1; }
status=$(cat "$slurm_dir/merge.status")
echo "slurm_benchmark: merge job $merge_job ended with status $status"
exit "$status"
