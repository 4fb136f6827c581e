#!/usr/bin/env bash
# What the launch files set up, read with roslaunch's own loader (no master, no nodes):
#  - every node of evaluate.launch, pipeline.launch, serve.launch and sim.launch, as nodes and
#    as nodelets, deletes its private parameters first (clear_params), so nothing an earlier
#    session left on the master (`dynparam set`, `rosparam set`) changes a run;
#  - the policy server of evaluate.launch and pipeline.launch starts from the template and
#    answers each observation once (publish_command false);
#  - nodelets are loaded without a bond (a heartbeat timing out under load unloads them);
#  - evaluate.launch rviz:=true runs the simulator in real time, keeps the launch up while rviz
#    runs (rviz required, no end_launch, evaluator not required), lockstep without rviz;
#  - serve.launch command_topic:=NAME remaps the server's command output.
#   ADR_WS=<workspace> test/scripts/launch_files_test.sh
set -uo pipefail
export PATH="/usr/sbin:/usr/bin:/sbin:/bin"
: "${ADR_WS:?set ADR_WS to the catkin workspace}"
set +u
source "$ADR_WS/devel/setup.bash"
set -u
exec /usr/bin/python3 - <<'PY'
import sys
import roslaunch.config
import roslaunch.rlutil

failures = 0


def check(label, condition, detail=""):
    global failures
    if condition:
        print("ok: " + label)
    else:
        failures += 1
        print("FAIL: %s %s" % (label, detail), file=sys.stderr)


def load(launch, *args):
    path = roslaunch.rlutil.resolve_launch_arguments(["adr_imitation", launch])[0]
    return roslaunch.config.load_config_default([(path, list(args))], None, verbose=False)


def param(config, name):
    return config.params[name].value if name in config.params else None


for nodelets in ("false", "true"):
    for launch, args, names in (
        ("evaluate.launch", ["model:=/tmp/m.adr"], ["adr_sim", "policy_server", "adr_evaluator"]),
        ("pipeline.launch", [], ["adr_trainer", "policy_server", "adr_sim", "adr_evaluator",
                                 "adr_pipeline"]),
        ("serve.launch", ["model:=/tmp/m.adr", "sim:=true"], ["policy_server", "adr_sim"]),
        ("sim.launch", [], ["adr_sim"]),
    ):
        config = load(launch, "use_nodelets:=" + nodelets, *args)
        label = "%s use_nodelets:=%s" % (launch, nodelets)
        for name in names:
            check("%s clears /%s/ first" % (label, name), "/%s/" % name in config.clear_params,
                  str(config.clear_params))
        for node in config.nodes:
            if node.package == "nodelet" and node.args.startswith("load "):
                check("%s loads %s without a bond" % (label, node.name),
                      node.args.split()[-1] == "--no-bond", node.args)
        if launch in ("evaluate.launch", "pipeline.launch"):
            check("%s: the server loads the template" % label,
                  param(config, "/policy_server/ood_max_rate") is not None)
            check("%s: one answer per observation" % label,
                  param(config, "/policy_server/publish_command") is False)

quick = load("evaluate.launch", "model:=/tmp/m.adr")
check("evaluate.launch: lockstep", param(quick, "/adr_sim/mode") == "lockstep")
check("evaluate.launch: the evaluator ends the launch",
      param(quick, "/adr_evaluator/end_launch") is True)
check("evaluate.launch: the server keeps the named model",
      param(quick, "/policy_server/follow_model_updates") is False)
watched = load("evaluate.launch", "model:=/tmp/m.adr", "rviz:=true")
required = {node.name: node.required for node in watched.nodes}
check("evaluate.launch rviz:=true: real time", param(watched, "/adr_sim/mode") == "realtime")
check("evaluate.launch rviz:=true: the launch stays up",
      param(watched, "/adr_evaluator/end_launch") is False and not required["adr_evaluator"])
check("evaluate.launch rviz:=true: closing rviz ends it", required.get("rviz") is True)
check("evaluate.launch rviz:=true: tf and markers",
      param(watched, "/adr_sim/tf_every") == 1 and param(watched, "/adr_sim/markers_every") == 1)
remapped = load("serve.launch", "model:=/tmp/m.adr", "command_topic:=/arm_controller/command")
check("serve.launch command_topic:=...",
      param(remapped, "/policy_server/command_topic") == "/arm_controller/command")
print("launch_files_test: %d failures" % failures)
sys.exit(1 if failures else 0)
PY
