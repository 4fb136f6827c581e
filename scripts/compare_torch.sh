#!/usr/bin/env bash
# The learning core against PyTorch in one run: for 1 and 2 threads, adr_core_benchmark and
# bench/torch_phases.py (Debian's python3-torch) in alternation, ours first and last (ours, torch,
# ours, ... : ROUNDS torch runs, each between two of ours); prints each phase's rates and the
# ratio ours / torch, the median over the rounds of (mean of the two runs of ours around a torch
# run) / (that run). Then the ELBO step's share of the best float32 product rate, measured by
# adr_core_benchmark in alternating rounds of its own (each run's median), and the layer
# products by our kernels, Eigen and OpenBLAS (the BLAS PyTorch uses) at the same thread count.
#   scripts/compare_torch.sh [--portable] [--rounds N] [OUT_DIR]
#                                                  (needs scripts/install_deps.sh --bench)
# --portable measures the default build (.ws) instead of the native one (.ws_native). On a
# machine whose speed drifts (a VM on a busy host) use --rounds 3 or more.
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
portable=0 rounds=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --portable) portable=1; shift ;;
    --rounds)
      [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "compare_torch: --rounds needs a count >= 1" >&2; exit 2; }
      rounds="$2"; shift 2 ;;
    -*) echo "compare_torch: unknown option $1 (--portable, --rounds N)" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [[ "$portable" == 1 ]]; then
  export ADR_WS="${ADR_WS:-$repo/.ws}"
else
  # measured builds: their own workspace, compiled for this machine's CPU (-march=native)
  export ADR_WS="${ADR_WS:-$repo/.ws_native}"
  export ADR_CATKIN_ARGS="${ADR_CATKIN_ARGS:-} -Dadr_imitation_NATIVE_ARCH=ON"
fi
source "$repo/scripts/setup.sh"
set -u
out="${1:-$repo/output/compare_torch}"
mkdir -p "$out"
ours="$ADR_WS/devel/lib/adr_imitation/adr_core_benchmark"
[[ -x "$ours" ]] || { echo "compare_torch: build first ($ours missing)" >&2; exit 2; }
/usr/bin/python3 -c "import torch" 2>/dev/null ||
  { echo "compare_torch: python3-torch missing (scripts/install_deps.sh --bench)" >&2; exit 2; }
echo "compare_torch: $(date -u +%F) $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); $rounds round(s)"
# the median of the numbers on standard input, one per line
median() { sort -g | awk '{ value[NR] = $1 } END { print value[int((NR + 1) / 2)] }'; }
# the rate of a phase in one output file
rate() { awk -v key="${1}_steps_per_s:" '$1 == key { print $2 }' "$2"; }
for threads in 1 2; do
  "$ours" --threads "$threads" > "$out/ours_${threads}_0.txt"
  for ((round = 1; round <= rounds; ++round)); do
    /usr/bin/python3 "$repo/bench/torch_phases.py" --threads "$threads" \
      > "$out/torch_${threads}_${round}.txt"
    "$ours" --threads "$threads" > "$out/ours_${threads}_${round}.txt"
  done
  echo
  echo "threads $threads"
  printf '| %-22s | %-17s | %-9s | %-6s |\n' phase "ours (median) /s" "torch /s" ratio
  printf '|%s|%s|%s|%s|\n' ------------------------ ------------------- ----------- --------
  for phase in vae_train ade is_density_eval is_density_eval_L10 policy_train \
    bc_actor_update_only; do
    rows=$(for ((round = 1; round <= rounds; ++round)); do
      before=$(rate "$phase" "$out/ours_${threads}_$((round - 1)).txt")
      after=$(rate "$phase" "$out/ours_${threads}_${round}.txt")
      torch=$(rate "$phase" "$out/torch_${threads}_${round}.txt")
      awk -v b="$before" -v a="$after" -v t="$torch" 'BEGIN { print (a + b) / 2, t, (a + b) / 2 / t }'
    done)
    ours_rate=$(cut -d' ' -f1 <<< "$rows" | median)
    torch_rate=$(cut -d' ' -f2 <<< "$rows" | median)
    ratio=$(cut -d' ' -f3 <<< "$rows" | median)
    awk -v p="$phase" -v o="$ours_rate" -v t="$torch_rate" -v r="$ratio" 'BEGIN {
      printf "| %-22s | %17.1f | %9.1f | %6.2f |\n", p, o, t, r }'
  done
  echo "ELBO step's share of the best float32 product rate (alternating rounds, each run's median):"
  grep -h '^elbo_share:' "$out"/ours_"${threads}"_*.txt | sed 's/^elbo_share: /  /'
  # the layer products as the networks run them (core::gemm), by Eigen and by OpenBLAS (PyTorch's BLAS)
  grep '^blas_gemm_gflops:' "$out/ours_${threads}_0.txt" | sed 's/^blas_gemm_gflops: /  /'
done
