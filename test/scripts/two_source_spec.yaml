# The pendulum's bags as two observation sources: the simulator's observation vector and its
# /joint_states (the hinge's position and velocity). The policy server composes them live; in
# lockstep both carry the same stamp, so every action pairs with the same step's joint states.
observation:
  - topic: /adr/observation
    type: adr_imitation/Observation
  - topic: /joint_states
    type: sensor_msgs/JointState
    joints: [hinge]
    fields: [position, velocity]
action:
  topic: /adr/action
  type: adr_imitation/Action
max_slop: 0.001
