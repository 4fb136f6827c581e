#!/usr/bin/env bash
# The main job: installs what is missing, builds, then runs the whole product on the built-in
# default task (pendulum swing-up with its scripted expert): collects demonstration and
# suboptimal bags, trains ADR and the baselines for three seeds, evaluates every model in closed
# loop through the ROS nodes (simulator, policy server, evaluator), prints the score table and
# writes the plots to output/pendulum/. Settings: see scripts/run_pipeline.sh (ADR_* variables).
set -eo pipefail
exec "$(cd "$(dirname "$0")" && pwd)/run_pipeline.sh" "$@"
