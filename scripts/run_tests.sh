#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, builds the tests and runs them with
# ctest. Exits non-zero when any test fails or no test is found (ctest decides, never
# `catkin_make run_tests`, whose exit code ignores failures).
set -eo pipefail
repo="$(cd -P "$(dirname "$0")/.." && pwd)"
"$repo/scripts/install_deps.sh" --test
source "$repo/scripts/setup.sh"
set -u
cd "$ADR_WS"
echo "tests: building test binaries"
catkin_make tests -j"$(nproc)" > "$ADR_WS/build_tests.log" 2>&1 \
  || { tail -n 60 "$ADR_WS/build_tests.log" >&2; echo "tests: build failed" >&2; exit 1; }
cd "$ADR_WS/build"
ctest --output-on-failure --no-tests=error --timeout 900 "$@"
