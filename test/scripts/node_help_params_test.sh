#!/usr/bin/env bash
# Every node's --help names real parameters: each `_name:=value` its usage shows is passed, as
# shown, to the node on a private master (placeholders such as MODEL.adr or DIR replaced by a
# real model file or directory), and the node must start with them: its ready line (or, for a
# node without one, still running after a few seconds), no "unknown parameter" report. A
# negative control first: the misnamed `_model:=` the server's help once showed is caught.
#   ADR_WS=<workspace> test/scripts/node_help_params_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
repo="$(cd -P "$(dirname "$0")/../.." && pwd)"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
work=$(mktemp -d /tmp/adr_node_help_test.XXXXXX)
fail() { echo "node_help_params_test: $*" >&2; exit 1; }
set +u
source "$ADR_WS/devel/setup.bash"
set -u
export ROS_HOSTNAME=localhost ROS_HOME="$work/ros_home"
source "$repo/test/scripts/test_helpers.sh"
source "$repo/scripts/ros_evaluation.sh"
# SIGINT, then SIGKILL after 5 s (a node busy in a long step may not see the first)
stop_node() {
  kill -INT "$1" 2> /dev/null
  for _ in $(seq 50); do
    kill -0 "$1" 2> /dev/null || break
    sleep 0.1
  done
  kill -KILL "$1" 2> /dev/null
  wait "$1" 2> /dev/null
}
cleanup() {
  stop_private_master
  rm -rf "$work"
}

# the line each node logs once it is up ("" = none: it must just stay up)
declare -A ready=(
  [sim_node]="adr sim: task "
  [policy_server_node]="adr policy server: .*observations: "
  [trainer_node]="adr trainer: ready"
  [evaluator_node]=""
  [pipeline_node]="adr pipeline: 1/4 collected"
)

# `_name:=value` of a usage text, one per line ("__name:=" remappings and _NAME:=VALUE
# placeholders excluded)
shown_parameters() {
  grep -oE '(^|[][[:space:]])_[a-z][a-z0-9_]*:=[^][:space:];,)]*' | sed -E 's/^[][[:space:]]//'
}

# a placeholder value of a usage text replaced by a real one; the text itself otherwise
real_value() {
  local node="$1" value="$2"
  case "$value" in
    MODEL.adr) echo "$work/model.adr" ;;
    DIR) mkdir -p "$work/${node}_dir" && echo "$work/${node}_dir" ;;
    SCORES.csv) echo "$work/${node}_scores.csv" ;;
    *[A-Z]*[A-Z]*) return 1 ;;  # another placeholder: the test does not know what it stands for
    *) echo "$value" ;;
  esac
}

# starts NODE with ARGS, waits for its ready line (or 3 s), stops it; prints why on failure
start_node() {
  local node="$1"
  shift
  local log="$work/$node.log" pattern="${ready[$node]}" started="" pid tick
  # line-buffered: ROS_INFO goes to stdout, which a file would otherwise hold back until exit
  (cd "$work" && exec stdbuf -oL rosrun adr_imitation "$node" "$@" > "$log" 2>&1) &
  pid=$!
  for tick in $(seq 200); do
    kill -0 "$pid" 2> /dev/null || break
    if [[ -n "$pattern" ]] && grep -qE "$pattern" "$log"; then
      started=yes
      break
    fi
    [[ -z "$pattern" && $tick -ge 30 ]] && { started=yes; break; }
    sleep 0.1
  done
  # up for a moment longer: a refused parameter would stop it now
  sleep 0.5
  kill -0 "$pid" 2> /dev/null || started=""
  stop_node "$pid"
  if grep -q "unknown parameter" "$log"; then
    echo "$node $*: $(grep "unknown parameter" "$log")"
    return 1
  fi
  [[ -n "$started" ]] ||
    { echo "$node $* did not start${pattern:+ (no '$pattern')}: $(tail -5 "$log")"; return 1; }
}

make_tiny_model "$work" || fail "building the model: $(tail -3 "$work/tools.log")"
start_private_master "$work/roscore.log"
trap cleanup EXIT

# the negative control: a misnamed parameter is reported (the check below can fail)
# (under a name of its own: a private parameter stays on the master after the node ends)
why=$(start_node policy_server_node __name:=negative_control "_model:=$work/model.adr") &&
  fail "policy_server_node _model:= was not reported as unknown: $(cat "$work/policy_server_node.log")"
grep -q "unknown parameter ~model (did you mean ~model_path?)" <<< "$why" ||
  fail "the negative control failed otherwise: $why"

checked=()
for node in sim_node policy_server_node trainer_node evaluator_node pipeline_node; do
  help=$(rosrun adr_imitation "$node" --help 2>&1) || fail "$node --help: $help"
  args=()
  while IFS= read -r shown; do
    [[ -n "$shown" ]] || continue
    name="${shown%%:=*}" value="${shown#*:=}"
    real=$(real_value "$node" "$value") ||
      fail "$node --help shows $shown: a placeholder this test has no value for (add it)"
    args+=("$name:=$real")
  done < <(shown_parameters <<< "$help")
  ((${#args[@]})) || fail "$node --help shows no _name:= parameter: $help"
  why=$(start_node "$node" "${args[@]}") || fail "$why"
  checked+=("$node ${args[*]}")
done
echo "node_help_params_test: every parameter of every node's --help is known and the node starts:"
printf '  %s\n' "${checked[@]}"
