#!/usr/bin/env bash
# The learning core against PyTorch in one run: for 1 and 2 threads, adr_core_benchmark and
# bench/torch_phases.py (Debian's python3-torch) in alternation, ours first and last (ours, torch,
# ours, ... : ROUNDS torch runs, each between two of ours); prints each phase's median rates and
# the ratio ours / torch: the median, over every torch run and each of the two runs of ours next
# to it, of (that run of ours) / (the torch run), so that one run slowed by the machine moves it
# little. Then the ELBO step's share of the best float32 product rate, measured by
# adr_core_benchmark in alternating rounds of its own (each run's median), and the layer
# products by our kernels, Eigen and OpenBLAS (the BLAS PyTorch uses) at the same thread count.
#   scripts/compare_torch.sh [--portable] [--rounds N] [--report-only] [OUT_DIR]
#                                                  (needs scripts/install_deps.sh --bench)
# --portable measures the default build (.ws) instead of the native one (.ws_native);
# --report-only prints the tables of the runs already in OUT_DIR. On a machine whose speed
# drifts (a VM on a busy host) use --rounds 3 or more.
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
portable=0 rounds=1 report_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --portable) portable=1; shift ;;
    --report-only) report_only=1; shift ;;
    --rounds)
      [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "compare_torch: --rounds needs a count >= 1" >&2; exit 2; }
      rounds="$2"; shift 2 ;;
    -*) echo "compare_torch: unknown option $1 (--portable, --rounds N, --report-only)" >&2; exit 2 ;;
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
if [[ "$report_only" == 1 ]]; then
  echo "compare_torch: the runs in $out"
else
  echo "compare_torch: $(date -u +%F) $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); $rounds round(s)"
fi
# the median of the numbers on standard input, one per line (the mean of the middle two when even)
median() {
  sort -g | awk '{ value[NR] = $1 }
    END { print NR % 2 ? value[(NR + 1) / 2] : (value[NR / 2] + value[NR / 2 + 1]) / 2 }'
}
# the rate of a phase in one output file
rate() { awk -v key="${1}_steps_per_s:" '$1 == key { print $2 }' "$2"; }
for threads in 1 2; do
  if [[ "$report_only" == 1 ]]; then
    rounds=$(ls "$out"/torch_"${threads}"_*.txt 2>/dev/null | wc -l)
    [[ "$rounds" -ge 1 ]] || { echo "compare_torch: no runs in $out" >&2; exit 2; }
  else
    "$ours" --threads "$threads" > "$out/ours_${threads}_0.txt"
    for ((round = 1; round <= rounds; ++round)); do
      /usr/bin/python3 "$repo/bench/torch_phases.py" --threads "$threads" \
        > "$out/torch_${threads}_${round}.txt"
      "$ours" --threads "$threads" > "$out/ours_${threads}_${round}.txt"
    done
  fi
  echo
  echo "threads $threads"
  printf '| %-22s | %-17s | %-9s | %-6s |\n' phase "ours (median) /s" "torch /s" ratio
  printf '|%s|%s|%s|%s|\n' ------------------------ ------------------- ----------- --------
  for phase in vae_train ade is_density_eval is_density_eval_L10 policy_train \
    bc_actor_update_only; do
    ratios=$(for ((round = 1; round <= rounds; ++round)); do
      torch=$(rate "$phase" "$out/torch_${threads}_${round}.txt")
      for neighbour in $((round - 1)) "$round"; do
        awk -v o="$(rate "$phase" "$out/ours_${threads}_${neighbour}.txt")" -v t="$torch" \
          'BEGIN { print o / t }'
      done
    done | median)
    ours_rate=$(for ((round = 0; round <= rounds; ++round)); do
      rate "$phase" "$out/ours_${threads}_${round}.txt"; done | median)
    torch_rate=$(for ((round = 1; round <= rounds; ++round)); do
      rate "$phase" "$out/torch_${threads}_${round}.txt"; done | median)
    awk -v p="$phase" -v o="$ours_rate" -v t="$torch_rate" -v r="$ratios" 'BEGIN {
      printf "| %-22s | %17.1f | %9.1f | %6.2f |\n", p, o, t, r }'
  done
  echo "ELBO step's share of the best float32 product rate (alternating rounds, each run's median):"
  grep -h '^elbo_share:' "$out"/ours_"${threads}"_*.txt | sed 's/^elbo_share: /  /'
  # the layer products as the networks run them (core::gemm), by Eigen and by OpenBLAS (PyTorch's BLAS)
  grep '^blas_gemm_gflops:' "$out/ours_${threads}_0.txt" | sed 's/^blas_gemm_gflops: /  /'
done
