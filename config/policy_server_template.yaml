# Parameters of the policy server (policy_server_node), loaded into its private namespace by
# launch/serve.launch. Every value shown is the default. The server answers observations with
# actions from a trained model file, guards every answer, reloads models without stopping and
# reports on /diagnostics.
#
# Checking: a value of the wrong type (a string for a number, 2.5 for an integer) or out of
# range (a negative stale_timeout, rate 0 in fixed_rate mode) stops the node at start-up with a
# message naming the parameter, exit code 1. A private parameter the server does not know (a
# misspelling) is reported by name with the nearest known one, as a warning and in
# /diagnostics ("unknown parameter 1", ...), and the default stays in force.
#
# Topics (every name, the data spec's included, resolves relative to the node's namespace, so
# __ns:=robot1, <group ns="robot1"> and remapping work as for any ROS node):
#   in   adr/observation           adr_imitation/Observation   (~observation_input, below)
#   out  adr/action                adr_imitation/Action: data + observation_stamp = the stamp
#                                  of the observation it answers
#   out  adr/command               the model's command type (its data spec's action: Twist,
#                                  TwistStamped, WrenchStamped, JointState, JointTrajectory, a
#                                  Joy label's output type), std_msgs/Float64MultiArray (the
#                                  ros_control group command) for the array types and for
#                                  models without a data spec; remap it onto the controller's
#                                  topic, e.g. command_topic: /cmd_vel
#   out  ~ood                      adr_imitation/OodScore, one per OOD evaluation
#   out  ~active_model             std_msgs/String (latched): path of the last accepted model
#   out  /diagnostics              model identity and training summary, observation rate (a
#                                  WARN for a dead or slow input: observation_grace_period),
#                                  latency, counts of every guard event, OOD state
#   in   adr_trainer/model_updates  std_msgs/String: a new model's path (~model_updates_topic)
# Services:
#   ~load_policy  adr_imitation/LoadPolicy  path -> success, message, summary. The file is
#                 loaded and validated (checksum, version, dimensions, data spec) on a loader
#                 thread and swapped in atomically; the control path never waits for it. Any
#                 failure keeps the running policy serving and the message says why.
#   ~set_parameters (dynamic_reconfigure) the live-tunable limits, marked [live] below:
#                 rosrun dynamic_reconfigure dynparam set /policy_server max_action_change 0.05
#                 A change is applied between two observations: the running model is rebuilt
#                 with the new limits on the loader thread and swapped in like a hot reload
#                 (no lock on the act path). It is checked by the start-up rules below: a bad
#                 value (stale_timeout -1, max_action_change nan, ood_threshold inf) refuses
#                 the whole request with the start-up message ("~stale_timeout must be >= 0 s
#                 (0 = no watchdog), got -1"), in the log and in /diagnostics ("last refused
#                 reconfiguration"), and the values in force stay and are published back
#                 (dynparam get shows them). The numbers have no range of their own: nothing
#                 is clamped silently.
#
# Threads: observations, the action, the timers and diagnostics run on one control thread; the
# action is computed on it without any thread team (Eigen's products are limited to the
# calling thread), and the OOD score after the action is published (before it only with
# ood_safe_action). Loads, announcements and reconfigurations run on a loader thread. With
# realtime_priority (below) the act path gets a SCHED_FIFO thread of its own and diagnostics
# stay on the normal-priority one.

# --- model ---

# Model file loaded at start-up ("" = start without a policy and wait for ~load_policy or the
# trainer's topic; nothing is published until a model is loaded). A start-up model that fails
# to load stops the node (exit code 1). Once a model is loaded, every replacement must have the
# same observation and action dimensions (the subscriptions and publishers are fixed).
model_path: ""

# Topic of the trainer's new-model announcements (std_msgs/String with a model path; the
# trainer node latches it). "" disables. Relative: a server in namespace robot1 listens to
# /robot1/adr_trainer/model_updates (remap it to share one trainer).
model_updates_topic: adr_trainer/model_updates
# Which model serves, in order:
#   1. ~load_policy: always loads (the caller asked for that file);
#   2. ~model_path, at start-up; an announcement of a file written (modification time) before
#      the server started does not replace it - typically the trainer's latched, older model;
#   3. announcements of files written later hot-load, unless follow_model_updates is false.
# Without ~model_path, the newest announcement (the latched one included) loads.
follow_model_updates: true

# --- observations ---

# Where the observation vector comes from:
#   auto                 the data spec of ~model_path's model (or ~data_spec_file) when there is
#                        one, else observation_message
#   observation_message  adr_imitation/Observation on ~observation_topic carries the whole
#                        vector (the simulator's topic; models trained on its bags)
#   data_spec            compose the vector from the topics of the data spec (JointState,
#                        Odometry, Imu, LaserScan, Wrench, Joy, Pose, Twist, Point,
#                        Float64MultiArray, Observation and tf sources) with the very code bag
#                        ingestion used for training; a reloaded model must have the same
#                        observation sources and max_slop. tf sources are read by a tf2
#                        listener (/tf, /tf_static) and looked up at the trigger's stamp; like
#                        tf2_ros::MessageFilter the trigger waits (at most source_wait) for tf
#                        data at or after its stamp, then takes the newest transform within
#                        max_slop or counts an incomplete observation
observation_input: auto
observation_topic: adr/observation
# data_spec: the spec file when starting without a model (see config/data_spec_template.yaml)
data_spec_file: ""
# data_spec: every message on this source's topic composes one observation at its time (""
# = the first source). A source without a message within the spec's max_slop of that time
# makes the observation "incomplete" (the safe action is published).
trigger_topic: ""
# Sources stamped exactly like the trigger (a simulator's or a driver's topics of one step, e.g.
# /joint_states and adr/observation) arrive on separate connections in no fixed order. Once a
# source has carried a trigger's stamp, a trigger waits up to this long (seconds, steady time)
# for that source to reach its stamp, so the observation is composed from one step's messages
# and never from the previous step's. A source without any message yet holds the trigger until
# its first message or the next trigger. Sources with stamps of their own never delay it.
# 0 = compose at once.
source_wait: 0.1
# Subscriber and publisher queue sizes. Subscribers use TCP_NODELAY.
queue_size: 10
# Handle an observation in the thread that delivers it whenever the control path is free, else
# queue it for the control thread. In a nodelet manager with the simulator or a driver this
# makes the round trip a function call inside their publish() (the launch files set it with
# use_nodelets:=true); from another process the act path then runs on roscpp's network thread.
inline_callbacks: false

# --- real time ---

# SCHED_FIFO priority (1-99) of the act path; 0 = normal priority. The threads that receive an
# observation, act on it and publish the action run SCHED_FIFO at this priority, and the
# process's memory is locked (mlockall(MCL_CURRENT | MCL_FUTURE)) with their stacks
# pre-faulted, so that CPU-bound load at normal priority no longer delays the answer:
#   adr_act   the control thread: observation callbacks, the fixed-rate, watchdog and clock
#             timers (a control queue of their own);
#   ros_poll  roscpp's network thread: reads the observations of other processes and writes
#             the actions to them;
#   with inline_callbacks, a thread that delivers an observation inline (a publisher's, in a
#   nodelet manager) from its first observation on.
# The loader, the OOD worker, diagnostics and dynamic_reconfigure stay at normal priority. In a
# nodelet manager the memory lock and the network thread's priority apply to the whole manager.
# Needs CAP_SYS_NICE or an rtprio limit (limits.conf: "@realtime - rtprio 98"), and
# CAP_IPC_LOCK or "memlock unlimited"; docs/serving.md says what this does and does not
# promise on a kernel without PREEMPT_RT. /diagnostics shows "real time" and the locked memory.
realtime_priority: 0
# Without that permission: true = refuse to start, naming what is missing (exit code 1, or a
# nodelet that stays idle); false = run at normal priority and say so with a warning.
realtime_required: true

# --- acting ---

# every_observation: answer each observation as it arrives (lockstep simulation, event-driven
#                    drivers); between observations a watchdog publishes the safe action when
#                    the input is stale.
# fixed_rate:        act at ~rate Hz on the newest observation (the same one again when no new
#                    one arrived, until it is stale).
mode: every_observation
rate: 100.0
# every_observation: how often (Hz) the stale-input watchdog checks between observations
# (0 = never; then the stale timeout acts only when observations arrive).
watchdog_rate: 50.0

# ROS time (the clock, or the stamps of a source) going backwards - a simulator restart, a
# second `rosbag play --clock` - clears the stored messages of the data-spec composer and the
# fixed-rate mode's observation; the next complete observation is served by the policy again.
# It is logged once per jump and counted in /diagnostics ("time jumps backward/forward",
# "observation timeline restarts"). The clock is checked at every observation and at 20 Hz
# (backward steps only). A forward step between two consecutive observations larger than this
# (seconds, beyond the wall time elapsed between them) counts as a jump too (0 = only backward
# jumps); normal progress is one control period per observation at any real-time factor, so a
# lockstep simulator running hundreds of times faster than wall time never looks like a jump. The stale watchdog and the rate limit run on the monotonic clock
# and are not reset: the last published action stays what the actuator was last sent.
time_jump_forward_threshold: 10.0

# Publish adr_imitation/Action on ~action_topic and the model's command type on
# ~command_topic (fixed by the first model, or by ~data_spec_file: a reload whose command type
# or mapping differs is refused, naming both). (The lockstep simulator accepts either; once it has an Action it ignores the
# commands, which carry no stamp to say which observation they answer.)
action_topic: adr/action
command_topic: adr/command
publish_action: true
publish_command: true

# --- safety (each guard counted in /diagnostics, with a throttled warning) ---

# What is published instead of the policy's action after a non-finite or wrong-length
# observation, on stale input and (optionally) out of distribution:
#   hold_last  the last published action (zeros before the first one)
#   zero       all zeros
#   fixed      ~safe_action_values (one value per action dimension)
# The safe action is clamped to the limits but not rate limited.
safe_action: hold_last
safe_action_values: []

# [live] Seconds (wall clock, monotonic) without a valid observation after which the safe
# action is published until fresh input returns, like diff_drive_controller's cmd_vel_timeout.
# Counted from the first observation on; 0 disables; negative is refused.
stale_timeout: 0.5

# [live] Clamp every action to the limits: by default the action range of the model's training
# data; action_min / action_max override it (one number for every dimension, or a list with
# one per dimension; a list of the wrong length makes the load fail with a message).
clamp: true
# action_min: [-2.0]
# action_max: [2.0]

# [live] Largest change of every action value from one published action to the next (0 = off;
# one number).
max_action_change: 0
# Per-dimension limits (a list, one per action value; 0 = off for that value). Where both are
# on, the smaller applies.
max_action_change_per_dimension: []

# --- out-of-distribution monitor (models trained with density models: adr, adr_no_ade) ---

# Scores log P*(pi(s)|s) of the policy's action under the model's expert VAE (importance
# sampled with a fixed noise draw: deterministic, allocation-free) and a state-support score
# (how far outside the training data's observation range, in standard deviations). Published
# on ~ood and in /diagnostics.
ood_enabled: true
# [live] Below this log density a state is out of distribution (warning, counted). Unset:
# calibrated from the quantiles, stored in the model by the trainer, of log P*(pi(s)|s) for the
# final policy's own actions at the demonstration states: q1 - ood_margin * (q50 - q1).
# [live] ood_threshold_calibrated: true = the calibrated value (default unless ood_threshold is
# given), false = ood_threshold.
# ood_threshold: -5.0
ood_margin: 1.0
# A state further than this many standard deviations outside the training data's observation
# range is out of distribution whatever the density says (far from its data the VAE's density
# extrapolates and can look normal); 0 disables this test.
ood_max_state_support: 3.0
# Importance samples per evaluation (cost grows linearly) and evaluate on every N-th action.
ood_samples: 16
ood_every: 1
# At most this many scores per second (Hz, 0 = every ood_every-th action). The scores after the
# action run on a nice-19 thread, but on a machine with few cores they still take CPU from the
# control loop: with the default 256-256 VAE and 16 samples, scoring every action of a closed
# loop at ~7000 observations/s added ~45 us to the p50 round trip on a 2-core machine (see the
# README's benchmark); at 100 Hz the cost is not measurable. With ood_safe_action the score
# decides the action, so every ood_every-th action is scored, before it, whatever this says.
ood_max_rate: 100.0
# [live] Publish the safe action while out of distribution (otherwise only warn). The score is
# then needed before each action, so it is computed on the critical path: the action waits for
# it (tens of microseconds with the default 256-256 VAE and 16 samples; see the benchmark).
ood_safe_action: false
# Seed of the fixed estimator noise.
ood_seed: 0

# --- diagnostics ---

# Seconds (wall) between /diagnostics updates.
diagnostic_period: 1.0

# A dead or slow input turns /diagnostics WARN, the reason as its message, and the log says so
# once (a warning when it starts, "input back: ..." when observations arrive again). Checked
# 4 times a second, from the moment the server has a model to serve (at start-up with
# ~model_path, else from the first load).
# Seconds in which the first observation must arrive (0 = never warn of a dead input). A server
# whose topic is remapped to one nobody publishes says "no observation from
# adr_imitation/Observation on /adr/nobody in the 5 s since start (observation_grace_period)".
observation_grace_period: 5.0
# Observations per second the input should deliver (0 = no rate band). After the grace period
# a rate outside the band, below expected_observation_rate * (1 - observation_rate_tolerance)
# or above expected_observation_rate * (1 + observation_rate_tolerance), measured over 1 s (or
# over 10 expected observations when that is longer), is a warning; it ends once the rate is
# back within half the tolerance of the expected rate (no flapping at the edge).
expected_observation_rate: 0.0
observation_rate_tolerance: 0.25
# Actions per second the server should publish (0 = no rate band): one per observation in
# every_observation mode, ~rate in fixed_rate mode; safe actions count too. Judged like the
# observation rate, from the first published action on: a rate below
# expected_action_rate * (1 - action_rate_tolerance) (the input slowed down, observations
# refused, the control thread overloaded, the output stopped) or above
# expected_action_rate * (1 + action_rate_tolerance) turns /diagnostics WARN, e.g.
# "published actions at 12.0 Hz, below the expected 100 Hz (the band starts at 75 Hz;
# expected_action_rate, action_rate_tolerance)"; the log says so once, and once
# ("action rate back in the band: ...") when it is back within half the tolerance.
expected_action_rate: 0.0
action_rate_tolerance: 0.25
