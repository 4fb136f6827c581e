#!/usr/bin/env bash
# The install space on its own: `catkin_make install` into a temporary prefix, then, in a clean
# environment that sources only that prefix (no devel space, no source tree on any path):
# `rosrun adr_imitation X --help` for every installed executable, the built-in tasks found in
# the prefix, bags collected and a model trained by the installed tools, and evaluate.launch
# run end to end (a short lockstep evaluation with its own master).
#   ADR_WS=<workspace> test/scripts/install_space_test.sh
set -euo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
ws="$(cd "$ADR_WS" && pwd)"
prefix=$(mktemp -d /tmp/adr_install_space.XXXXXX)
trap 'rm -rf "$prefix"' EXIT
fail() { echo "install_space_test: $*" >&2; exit 1; }

# install from the existing build into the temporary prefix. cmake runs in a clean
# environment: a sourced devel space on CMAKE_PREFIX_PATH would become an underlay of the
# install space (and bring the source tree onto ROS_PACKAGE_PATH)
clean_cmake() { (cd "$ws/build" && env -i HOME="$HOME" PATH="$PATH" cmake "$@" .); }
{ clean_cmake -DCMAKE_INSTALL_PREFIX="$prefix/install" > "$prefix/configure.log" 2>&1 &&
    (cd "$ws/build" && env -i HOME="$HOME" PATH="$PATH" make -j"$(nproc)" install) \
      > "$prefix/install.log" 2>&1; } ||
  { tail -30 "$prefix/install.log" "$prefix/configure.log" >&2 2>/dev/null; fail "install failed"; }
# the build keeps installing into the workspace's own install space afterwards
clean_cmake -DCMAKE_INSTALL_PREFIX="$ws/install" > /dev/null 2>&1 || true
[[ -f "$prefix/install/setup.bash" ]] || fail "no setup.bash in the install space"

cat > "$prefix/check.sh" <<'CHECK'
set -eo pipefail
source "$PREFIX/install/setup.bash"
set -u
fail() { echo "install_space_test: $*" >&2; exit 1; }
export ROS_HOSTNAME=localhost
for variable in ROS_PACKAGE_PATH LD_LIBRARY_PATH CMAKE_PREFIX_PATH PYTHONPATH PATH; do
  case ":${!variable:-}:" in
    *"$WS/devel"*|*"$WS/src"*|*"$SOURCE"*) fail "$variable reaches outside the install space: ${!variable}" ;;
  esac
done
package=$(rospack find adr_imitation)
[[ "$package" == "$PREFIX/install/share/adr_imitation" ]] || fail "rospack finds $package"
for file in launch/evaluate.launch config/sim_node.yaml config/sim.rviz tasks/pendulum/task.yaml \
  config/data_spec_template.yaml config/policy_server_template.yaml nodelet_plugins.xml; do
  [[ -f "$package/$file" ]] || fail "$file is not installed"
done
cd "$PREFIX"
source "$SOURCE/test/scripts/test_helpers.sh"
why=$(check_executables_help) || fail "$why"
make_tiny_model "$PREFIX" || fail "the installed collect / adr_train: $(tail -5 tools.log)"
source "$SOURCE/scripts/ros_evaluation.sh"
start_private_master "$PREFIX/roscore.log"
why=$(check_evaluate_launch "$PREFIX" nodes) || fail "$why"
# the nodelets from the install space (plugin description and library found there)
why=$(check_evaluate_launch "$PREFIX" nodelets use_nodelets:=true) || fail "$why"
echo "install_space_test: the install space runs on its own (${#ADR_EXECUTABLES[@]} executables, evaluate.launch with nodes and nodelets)"
CHECK
source_dir="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
env -i HOME="$HOME" PATH="$PATH" PREFIX="$prefix" WS="$ws" SOURCE="$source_dir" \
  bash "$prefix/check.sh"
