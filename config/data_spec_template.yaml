# Data spec: how rosbags become a training dataset (and, stored in the model file, how the policy
# server composes observations from live topics exactly as training did).
#
# Used by `rosrun adr_imitation adr_train --data-spec FILE` and by the trainer node (~data_spec parameter or the
# data_spec field of ~retrain). Without a data spec the trainer reads the simulator's bags as
# written by `collect`: this file, minus the commented examples, is that default.
#
# Unknown keys are errors (a typo must not be silently ignored); every error names its key,
# e.g. "data spec: observation[1].joints: sensor_msgs/JointState needs a non-empty list ...".

# --- observation: the sources of the observation vector, concatenated in this order ---------
# Each source reads one topic. Supported types and what they contribute:
#   adr_imitation/Observation    data[] (all of it, or the entries listed in `indices`)
#   std_msgs/Float64MultiArray   data[] (idem); no header, so `stamp: receive` is implied
#   sensor_msgs/JointState       for each of `fields` (position, velocity, effort; default
#                                position, velocity), the values of `joints` in the listed
#                                order, matched by name (any order and extra joints in the
#                                message are fine); field-major: all positions, then velocities
#   geometry_msgs/PoseStamped    fields among position, orientation (x y z w), or single
#                                components like position.x (default: position, orientation)
#   geometry_msgs/PointStamped   point (x y z) or point.x ... (default: point)
#   geometry_msgs/TwistStamped   linear, angular or linear.x ... (default: linear, angular)
#   geometry_msgs/Twist          idem; no header, so `stamp: receive` is implied
#   geometry_msgs/WrenchStamped  force, torque or force.x ... (default: force, torque)
#   nav_msgs/Odometry            position, orientation (the pose in header.frame_id), linear,
#                                angular (the twist in child_frame_id) or components
#                                (default: all four groups)
#   sensor_msgs/Imu              orientation, angular_velocity, linear_acceleration or
#                                components (default: all three)
#   sensor_msgs/LaserScan        the ranges, one value per ray, or with `sectors: N` the
#                                minimum of each of N equal sectors (REP 117: -inf and ranges
#                                below range_min read as range_min, +inf and ranges above
#                                range_max as range_max, NaN rays are skipped within a sector;
#                                a ray or sector of NaN only makes the message non-finite).
#                                `dim`: the number of rays (default: the first message's; a
#                                scan with another number of rays is dropped as wrong_dimension)
#   sensor_msgs/Joy              the `axes` and `buttons` listed by index (default: every axis,
#                                then every button)
#   tf2_msgs/TFMessage           a tf frame: `target_frame` and `source_frame` (the transform
#                                lookupTransform(target_frame, source_frame, t) gives: where
#                                source_frame is in target_frame), fields translation, rotation
#                                or components (default both); the topic defaults to /tf and
#                                its static transforms are read from /tf_static. The transform
#                                is looked up at each action's time (interpolated, or the newest
#                                one if at most max_slop older); where it cannot be (a frame
#                                that never appears, a tree that is not connected, a gap in the
#                                tf data) the action is dropped as no_transform, and the report
#                                names the frames and tf2's reason. In the server it is looked
#                                up at the trigger's stamp.
#   Orientations (PoseStamped, Odometry, Imu, tf's rotation): `orientation: quaternion` (x y z
#   w, the default) or `orientation: yaw` (sin and cos of the heading: orientation.sin_yaw,
#   orientation.cos_yaw; continuous where the angle wraps, for a planar robot)
# Per source:
#   stamp: header (default for types with a header) | receive (the bag's receive time; the
#          time the live subscriber received it)
#   time_offset: seconds added to the message time before pairing (sensor latency, clock skew)
#   dim: array types: the expected length of data[]. With dim, messages of another length are
#        dropped and counted ("wrong_dimension"); without it (0) the first message fixes the
#        length and a later change is an error ("dimension changed mid-bag"). The model file
#        always stores the resolved length.
#   indices: array types: which entries of data[] to keep, in this order (default: all)
observation:
  - topic: /adr/observation
    type: adr_imitation/Observation
    stamp: header
    time_offset: 0.0
    dim: 0
    indices: []
  # - topic: /joint_states
  #   type: sensor_msgs/JointState
  #   joints: [shoulder, elbow]
  #   fields: [position, velocity]
  # - topic: /target_pose
  #   type: geometry_msgs/PoseStamped
  #   fields: [position]
  #   time_offset: -0.004

# --- action: the topic whose messages are the labels ------------------------------------------
#   type: adr_imitation/Action (header + observation_stamp + data) or
#         std_msgs/Float64MultiArray (the ros_control group-command convention; no header)
#   stamp: observation_stamp (Action only, its default: the stamp of the observation it
#          answers; pairs each action with exactly that observation, whatever clock the
#          policy node had when it stamped its header) | header | receive
#   dim / indices / time_offset: as for observation sources (array types)
#   Other types: the policy server publishes the model's action in exactly this type on its
#   ~command_topic, so one remap connects it to the robot's controller:
#   geometry_msgs/Twist, geometry_msgs/TwistStamped, geometry_msgs/WrenchStamped
#                  fields: the components that make the action (default: all six), e.g.
#                  [linear.x, angular.z] for a differential drive; the others are sent as 0
#   sensor_msgs/JointState          joints (required, matched by name) and fields among
#                                   position, velocity, effort (default: position)
#   trajectory_msgs/JointTrajectory joints (required) and fields among positions, velocities,
#                                   accelerations, effort of its first point (default:
#                                   positions); time_from_start: seconds the server puts in its
#                                   one-point trajectories (default 0.1). A header stamped zero
#                                   ("start now", as controllers are often sent) counts as the
#                                   receive time.
#   sensor_msgs/Joy  a teleoperator's joystick as the label: axes (required, by index) times
#                    scale (default 1 each), and `output: {type, fields, joints,
#                    time_from_start}`, the command type the server publishes instead (any type
#                    above; default std_msgs/Float64MultiArray)
# The policy learns actions in the units they were recorded in (m/s for a Twist); clamp, rate
# limit and the safe action of the server work in those units. The simulator's adr_imitation/
# Action bags carry the task's [-1, 1] convention.
action:
  topic: /adr/action
  type: adr_imitation/Action
  stamp: observation_stamp
  time_offset: 0.0
  dim: 0
  indices: []

# --- pairing ------------------------------------------------------------------------------------
# Every action pairs with the newest message of every observation source at or before its time,
# if that message is at most max_slop seconds older. An action is dropped (and counted by reason
# in the validation report) when a source has no message yet (before_first_observation), is too
# old (slop_exceeded), has NaN/Inf values (non_finite) or the wrong size (wrong_dimension), or
# when the action's stamp goes backwards (non_monotonic_stamps). Observation messages whose
# stamp goes backwards are skipped and counted per topic.
max_slop: 0.05

# Ingestion fails when more than this share of a bag's actions (or of all actions) is dropped.
max_dropped_fraction: 0.1

# Several actions answering the same observation: a simulator in lockstep publishes an
# unanswered observation again after its timeout, and a slow policy answers every copy.
#   first_answer - pair only the first (the one the simulator applied); an adr_imitation/Action
#                  tells by its observation_stamp, other types by an unchanged time and
#                  unchanged observation messages. Counted as "repeated answers", not dropped.
#   every_answer - pair every action (a controller faster than its only sensor)
repeated_observation: first_answer

# --- episodes -----------------------------------------------------------------------------------
#   split: per_bag  - one episode per bag
#          topic    - a message on `topic` (any type; placed per `stamp`, below) ends the
#                     episode: actions at or before it belong to it (adr_imitation/EpisodeResult
#                     from the simulator, or any marker your robot publishes)
#          time_gap - a gap of more than `gap` seconds between consecutive actions starts a new
#                     episode
#   min_length: episodes with fewer pairs are left out (counted in the report)
episodes:
  split: topic
  topic: /adr/episode_result
  # split: topic places each marker at its header stamp when its type has a header (the
  # default; bags from `rosbag record` receive the marker later than it was stamped, after the
  # next episode's first actions), or at the bag's receive time with `stamp: receive`
  stamp: header
  gap: 1.0
  min_length: 1
  # an interval between consecutive actions of an episode longer than action_gap times the
  # bag's median interval means actions are missing (a recorder's queue overflowed, a node
  # stalled); such episodes, and those with actions dropped as slop_exceeded, are listed per
  # episode in the report with a warning
  action_gap: 1.5
  # true: leave episodes with gaps out of the dataset (counted as gap_episodes)
  drop_with_gaps: false
  # per role (optional): the demonstration bags and the suboptimal bags can split their own
  # way; each block takes the keys above, and a key it leaves out comes from this block. E.g.
  # operator demonstrations recorded one per bag without a marker, beside logs with markers:
  # demonstrations:
  #   split: per_bag
  # suboptimal:
  #   split: topic

# --- rewards (optional; needed by bc_top, reported as episode returns) --------------------------
#   source: none
#           topic          - std_msgs/Float64 on `topic`, placed at receive time + time_offset;
#                            each reward is added to the newest pair at or before it
#           episode_return - the episode_return of the adr_imitation/EpisodeResult on the
#                            episode topic (needs split: topic), spread evenly over the
#                            episode's pairs so that each episode sums to it; pairs after the
#                            last EpisodeResult of a bag are dropped (no_episode_return)
reward:
  source: episode_return
  topic: ""
  time_offset: 0.0

# --- bags (optional) ----------------------------------------------------------------------------
# Added to the bags given on the command line / in the retrain request. Demonstrations are the
# few expert runs (D*); suboptimal bags are ordinary logged operation of mixed quality (D^).
# bags:
#   demonstrations: [/data/teleop_1.bag, /data/teleop_2.bag]
#   suboptimal: [/data/log_2024_05_01.bag]
