#!/usr/bin/env bash
# The main job: installs what is missing, builds, then trains ADR (every weight mode), ADR
# without ADE and the BC baselines on the learning core's synthetic imitation problem for three
# seeds and prints the table. Extra arguments go to adr_synthetic_table (e.g. --preset default).
set -eo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
source "$repo/scripts/setup.sh"
set -u
exec "$ADR_WS/devel/lib/adr_imitation/adr_synthetic_table" --seeds 3 --preset quick "$@"
