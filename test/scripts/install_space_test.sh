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
  config/data_spec_template.yaml config/policy_server_template.yaml; do
  [[ -f "$package/$file" ]] || fail "$file is not installed"
done
for executable in sim_node policy_server_node trainer_node evaluator_node pipeline_node collect \
  adr_train adr_evaluate adr_benchmark adr_synthetic_table sim_reference_returns \
  adr_core_benchmark training_threads_benchmark adr_ingest_benchmark serve_benchmark \
  serve_latency_benchmark sim_benchmark sim_responder nodelet_benchmark; do
  out=$(rosrun adr_imitation "$executable" --help 2>&1) || fail "rosrun $executable --help: $out"
  grep -qi "usage" <<< "$out" || fail "rosrun $executable --help printed no usage: $out"
  case "$out" in *"loop detected"*) fail "rosrun $executable: $out" ;; esac
done
cd "$PREFIX"
source "$SOURCE/test/scripts/test_helpers.sh"
make_tiny_model "$PREFIX" || fail "the installed collect / adr_train: $(tail -5 tools.log)"
source "$SOURCE/scripts/ros_evaluation.sh"
start_private_master "$PREFIX/roscore.log"
timeout 300 roslaunch --wait adr_imitation evaluate.launch model:="$PREFIX/model.adr" \
  task:=pendulum episodes:=2 output:="$PREFIX/scores.csv" > evaluate.log 2>&1 ||
  fail "evaluate.launch: $(tail -20 evaluate.log)"
[[ $(wc -l < scores.csv) -eq 3 ]] || fail "evaluate.launch wrote $(wc -l < scores.csv) lines: $(cat scores.csv)"
# a successful evaluation ends the launch cleanly, without roslaunch's required-node banner
grep -q "REQUIRED process" evaluate.log && fail "evaluate.launch ended with: $(grep -A2 'REQUIRED' evaluate.log)"
grep -q "loop detected" evaluate.log && fail "roslaunch: find loop: $(grep 'loop' evaluate.log)"
# the nodelets from the install space (plugin description and library found there)
timeout 300 roslaunch --wait adr_imitation evaluate.launch model:="$PREFIX/model.adr" \
  task:=pendulum episodes:=2 output:="$PREFIX/scores_nodelets.csv" use_nodelets:=true \
  > evaluate_nodelets.log 2>&1 || fail "evaluate.launch use_nodelets:=true: $(tail -20 evaluate_nodelets.log)"
[[ $(wc -l < scores_nodelets.csv) -eq 3 ]] ||
  fail "evaluate.launch use_nodelets:=true wrote: $(cat scores_nodelets.csv) $(tail -20 evaluate_nodelets.log)"
echo "install_space_test: the install space runs on its own (19 executables, evaluate.launch with nodes and nodelets)"
CHECK
source_dir="$(cd -P "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
env -i HOME="$HOME" PATH="$PATH" PREFIX="$prefix" WS="$ws" SOURCE="$source_dir" \
  bash "$prefix/check.sh"
