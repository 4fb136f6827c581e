#!/usr/bin/env bash
# The learning core against PyTorch in one run: for 1 and 2 threads, adr_core_benchmark,
# bench/torch_phases.py (Debian's python3-torch), adr_core_benchmark again; prints each phase's
# rates and the ratio ours / torch (ours = the mean of its two runs), and the ELBO step's
# GFLOP/s as a share of the best float32 product rate measured in the same run, and the layer
# products by Eigen against OpenBLAS (the BLAS PyTorch uses) at the same thread count.
#   scripts/compare_torch.sh [--portable] [OUT_DIR]      (needs scripts/install_deps.sh --bench)
# --portable measures the default build (.ws) instead of the native one (.ws_native).
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
if [[ "${1:-}" == --portable ]]; then
  shift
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
# one ELBO step at the reference sizes: encoder and decoder forward and backward, batch 256
elbo_gflop=1.78
echo "compare_torch: $(date -u +%F) $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
for threads in 1 2; do
  "$ours" --threads "$threads" > "$out/ours_${threads}a.txt"
  /usr/bin/python3 "$repo/bench/torch_phases.py" --threads "$threads" > "$out/torch_${threads}.txt"
  "$ours" --threads "$threads" > "$out/ours_${threads}b.txt"
  echo
  echo "threads $threads"
  printf '| %-22s | %-17s | %-9s | %-6s |\n' phase "ours (2 runs) /s" "torch /s" ratio
  printf '|%s|%s|%s|%s|\n' ------------------------ ------------------- ----------- --------
  for phase in vae_train ade is_density_eval is_density_eval_L10 policy_train \
    bc_actor_update_only; do
    rate() { awk -v key="${phase}_steps_per_s:" '$1 == key { print $2 }' "$1"; }
    a=$(rate "$out/ours_${threads}a.txt"); b=$(rate "$out/ours_${threads}b.txt")
    t=$(rate "$out/torch_${threads}.txt")
    awk -v p="$phase" -v a="$a" -v b="$b" -v t="$t" 'BEGIN {
      printf "| %-22s | %7.1f / %7.1f | %9.1f | %6.2f |\n", p, a, b, t, (a + b) / 2 / t }'
  done
  gemm() { awk '$1 == "gemm_gflops:" { print ($3 > $5 ? $3 : $5) }' "$1"; }
  best=$(printf '%s\n' "$(gemm "$out/ours_${threads}a.txt")" "$(gemm "$out/ours_${threads}b.txt")" \
    "$(gemm "$out/torch_${threads}.txt")" | sort -g | tail -1)
  elbo=$(awk '$1 == "vae_train_steps_per_s:" { print $2 }' "$out/ours_${threads}a.txt" \
    "$out/ours_${threads}b.txt" | sort -g | tail -1)
  awk -v g="$elbo_gflop" -v e="$elbo" -v best="$best" 'BEGIN {
    printf "ELBO step %.1f GFLOP/s = %.2f of the best float32 product rate (%.1f GFLOP/s)\n",
      g * e, g * e / best, best }'
  # the layer products as the networks run them (core::gemm), by Eigen and by OpenBLAS (PyTorch's BLAS)
  grep '^blas_gemm_gflops:' "$out/ours_${threads}a.txt" | sed 's/^blas_gemm_gflops: /  /'
done
