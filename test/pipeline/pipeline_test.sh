#!/usr/bin/env bash
# The whole pipeline on a tiny configuration: collect -> train -> serve -> evaluate through ROS
# (scripts/run_pipeline.sh). Asserts that behaviour cloning of the pendulum demonstrations scores
# far above random in the ROS loop and that the ROS-loop and in-process scores of the same model
# on the same seeds agree (run_pipeline.sh itself fails when they do not).
set -euo pipefail
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d /tmp/adr_pipeline_test.XXXXXX)"
trap 'rm -rf "$out"' EXIT
ADR_SKIP_BUILD=1 ADR_TASK=pendulum ADR_DEMOS=10 ADR_SUBOPTIMAL=6 ADR_SEEDS=1 ADR_EPISODES=3 \
  ADR_PRESET=quick ADR_ALGORITHMS="bc_demo adr:stable_exponential" ADR_OUTPUT="$out" \
  ADR_TRAIN_ARGS="--set policy_hidden=128,128 --set policy_steps=3000" \
  "$repo/scripts/run_pipeline.sh"
score=$(awk -F, '$1 == "bc_demo" { print $3 }' "$out/scores.csv")
echo "bc_demo normalised score through ROS: $score"
awk -v s="$score" 'BEGIN { exit !(s > 60) }' || { echo "FAIL: bc_demo scored $score <= 60" >&2; exit 1; }
for file in scores.md scores.csv scores.png learning_curves.png; do
  [[ -s "$out/$file" ]] || { echo "FAIL: $file missing" >&2; exit 1; }
done
echo "pipeline test passed"
