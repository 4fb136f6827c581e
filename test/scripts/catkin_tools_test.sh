#!/usr/bin/env bash
# The package built by `catkin build` (Debian's catkin-tools) instead of catkin_make: a fresh
# workspace in a temporary folder, configured and built in a clean environment (testing off,
# as a release build would be), then from its devel space only: `rosrun adr_imitation X --help`
# for every executable, bags collected and a model trained by the tools, and evaluate.launch
# run end to end (a short lockstep evaluation with its own master). catkin-tools keeps one
# devel space per package (the "linked" layout), unlike catkin_make's merged one.
#   test/scripts/catkin_tools_test.sh
set -euo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
source_dir="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
work=$(mktemp -d /tmp/adr_catkin_tools.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "catkin_tools_test: $*" >&2; exit 1; }
[[ -x /usr/bin/catkin ]] || fail "catkin-tools is not installed (scripts/install_deps.sh installs it)"

# the package as a folder of links to the repository's entries (as scripts/setup.sh does; the
# repository's own .ws is left out)
package="$work/ws/src/adr_imitation"
mkdir -p "$package"
for entry in "$source_dir"/* "$source_dir"/.clang-format; do
  ln -s "$entry" "$package/$(basename "$entry")"
done
clean() { env -i HOME="$work" PATH="$PATH" "$@"; }
(cd "$work/ws" &&
  clean /usr/bin/python3 /usr/bin/catkin init &&
  clean /usr/bin/python3 /usr/bin/catkin config --cmake-args -DCMAKE_BUILD_TYPE=Release \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_ENABLE_TESTING=OFF &&
  clean /usr/bin/python3 /usr/bin/catkin build --no-status --no-notify -j"$(nproc)") \
  > "$work/build.log" 2>&1 || { tail -40 "$work/build.log" >&2; fail "catkin build failed"; }
[[ -f "$work/ws/devel/setup.bash" ]] || fail "no devel/setup.bash after catkin build"

cat > "$work/check.sh" <<'CHECK'
set -eo pipefail
source "$WORK/ws/devel/setup.bash"
set -u
fail() { echo "catkin_tools_test: $*" >&2; exit 1; }
export ROS_HOSTNAME=localhost ROS_HOME="$WORK/ros_home"
package=$(rospack find adr_imitation)
[[ "$package" == "$WORK/ws/src/adr_imitation" ]] || fail "rospack finds $package"
cd "$WORK"
source "$SOURCE/test/scripts/test_helpers.sh"
why=$(check_executables_help) || fail "$why"
make_tiny_model "$WORK" || fail "collect / adr_train: $(tail -5 tools.log)"
source "$SOURCE/scripts/ros_evaluation.sh"
start_private_master "$WORK/roscore.log"
why=$(check_evaluate_launch "$WORK" nodes) || fail "$why"
echo "catkin_tools_test: catkin build's devel space runs (${#ADR_EXECUTABLES[@]} executables, evaluate.launch)"
CHECK
env -i HOME="$work" PATH="$PATH" WORK="$work" SOURCE="$source_dir" bash "$work/check.sh"
