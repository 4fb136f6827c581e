# Data spec of the composer rostest: two joints' positions and velocities from /joint_states
# (the trigger) and one value from an Observation topic, composed into 5 values.
observation:
  - topic: /serve_test/joint_states
    type: sensor_msgs/JointState
    joints: [j1, j2]
    fields: [position, velocity]
  - topic: /serve_test/extra
    type: adr_imitation/Observation
    dim: 1
action:
  topic: /serve_test/action
  type: adr_imitation/Action
max_slop: 0.05
