#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, with Debian's clang) and runs each for a bounded time on
# its seed corpus. A crash, a leak, a timeout or an out-of-memory is a failure: the input is
# kept in <build>/crashes/<target>/ and the script exits 1.
#   scripts/fuzz.sh [--seconds N] [--build DIR] [--devel DIR] [TARGET...]
# Defaults: 60 s per target (CI), build folder .ws/build/fuzz, devel space .ws/devel, every
# target (model_file data_spec bag_check). For a long run: scripts/fuzz.sh --seconds 3600.
# The corpus grows in <build>/corpus/<target>/ and is reused by the next run.
set -euo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin:$PATH"
here="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=60
build="$here/.ws/build/fuzz"
devel="$here/.ws/devel"
targets=()
while (($#)); do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --devel) devel="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (--seconds, --build, --devel)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
((${#targets[@]})) || targets=(model_file data_spec bag_check)
compiler=$(command -v clang++-14 || command -v clang++ || true)
if [[ -z "$compiler" ]]; then
  echo "fuzz.sh: clang++ not found (scripts/install_deps.sh installs clang-14)" >&2
  exit 2
fi

if [[ ! -f "$devel/include/adr_imitation/Observation.h" ]]; then
  echo "fuzz.sh: no generated messages in '$devel/include' (build the workspace first," \
       "scripts/setup.sh, or give its devel space with --devel)" >&2
  exit 2
fi
# the build folder and the folder of its logs (<build>.configure.log beside it): a fresh clone
# has neither
mkdir -p "$build"
cmake -S "$here/fuzz" -B "$build" -DCMAKE_CXX_COMPILER="$compiler" \
  -DADR_MESSAGE_INCLUDE="$devel/include" > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log" >&2; exit 2; }
cmake --build "$build" -j"$(nproc)" -- --no-print-directory > "$build.build.log" 2>&1 ||
  { tail -50 "$build.build.log" >&2; exit 2; }
# seeds are rewritten each run (they follow the formats); found inputs stay
ASAN_OPTIONS=detect_leaks=0 "$build/fuzz_seeds" "$build/seeds" "$here/config/data_spec_template.yaml"

# the bag target writes each input to a file: keep those in a folder of this run
scratch=$(mktemp -d /tmp/adr_fuzz.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
export TMPDIR="$scratch"

status=0
for target in "${targets[@]}"; do
  corpus="$build/corpus/$target"
  crashes="$build/crashes/$target"
  mkdir -p "$corpus" "$crashes"
  echo "fuzz.sh: $target for ${seconds} s"
  if ! (cd "$crashes" && "$build/fuzz_$target" -max_total_time="$seconds" -timeout=20 \
          -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$crashes/" \
          "$corpus" "$build/seeds/$target" > "$build/$target.log" 2>&1); then
    echo "fuzz.sh: $target FAILED; input kept in $crashes; log $build/$target.log" >&2
    grep -E "ERROR|SUMMARY|abort|==[0-9]+==" "$build/$target.log" | head -20 >&2 || true
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$target.log" |
      sed "s/^/fuzz.sh: $target: /"
  fi
done
exit $status
