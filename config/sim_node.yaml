# Parameters of the simulator node (sim_node), loaded into its private namespace by
# launch/sim.launch. Every value shown is the default. A value of the wrong type or out of
# range stops the node with a message naming the parameter; a name the node does not know is
# logged with the nearest known one ("unknown parameter ~lockstep_timout (did you mean
# ~lockstep_timeout?)").

# Task: a built-in name (a folder of the package's tasks/; `rosrun adr_imitation collect --help`
# lists them) or the path of a task YAML, which names
# its MJCF (see tasks/*/task.yaml and config/sim_task_template.yaml).
task: pendulum

# lockstep: publish an observation, wait for the action that answers it, then step. Evaluation
#           is deterministic: the same policy and seed give the same episode.
# realtime: step at a fixed wall rate (control period / real_time_factor) with the latest action
#           held (zero-order hold); the measured factor is published on adr/sim/real_time_factor.
mode: lockstep

# lockstep: wall seconds to wait for an answer before warning and publishing the observation
# again (the simulation never steps without an answer).
lockstep_timeout: 1.0

# realtime: simulated seconds per wall second.
real_time_factor: 1.0

# realtime: run the loop thread under SCHED_FIFO at this priority (1-99; 0 = off), with the
# process's memory locked and its stack pre-faulted (docs/simulator.md). Needs CAP_SYS_NICE or an
# rtprio limit (limits.conf); ignored with a warning in lockstep mode.
realtime_priority: 0

# Without the permission for realtime_priority: true stops the node and names what is missing;
# false runs the loop at normal priority with a warning.
realtime_required: true

# Start the next episode as soon as one ends; when false the node waits for ~reset.
auto_reset: true

# Episode i (counted from node start) is reset with seed + i; ~reset can give its own seed.
seed: 0

# Overrides the task's max_episode_steps when > 0.
max_episode_steps: 0

# Stop after this many finished episodes / control steps (0 = run until shutdown).
max_episodes: 0
max_control_steps: 0

# Start paused (~unpause or ~step to go on).
start_paused: false

# Start the first episode only once adr/episode_result has this many subscribers, so that a
# listener started with the simulator (the evaluator, rosbag record) misses no episode;
# evaluate.launch and pipeline.launch set 1. Without an answering policy nothing runs anyway
# in lockstep, but a fast policy ends short episodes in milliseconds.
wait_for_result_subscribers: 0

# Publish tf (world -> every body) every N control steps and the geom markers every N control
# steps (0 = never).
tf_every: 1
markers_every: 10

# Written into EpisodeResult.behaviour.
behaviour_label: policy
# Handle an action in the thread that delivers it whenever the simulator can take it at once
# (in a nodelet manager with the policy server: inside the observation's publish(), no thread
# wake-up); the launch files set it with use_nodelets:=true.
inline_callbacks: false

# Not a private parameter: set /use_sim_time true (launch/sim.launch does) to have the node
# publish /clock in simulated time, monotonic across resets, and stamp everything with it.
