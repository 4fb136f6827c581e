# The reacher as an arm on ros_control publishes: /joint_states, its fingertip and the target only
# as tf frames (base_link -> fingertip, base_link -> target, as robot_state_publisher and a goal
# broadcaster would), commanded by a group effort command (std_msgs/Float64MultiArray, N m) on
# /arm_controller/command. Same model, dynamics, reward and expert as the reacher; the observation
# below is exactly what data_spec.yaml composes from those topics.
name: arm
model: ../reacher/model.xml
frame_skip: 4            # 0.02 s control period (50 Hz)
max_episode_steps: 200   # 4 s
observation:
  - {type: joint_pos, joints: [shoulder, elbow]}
  - {type: joint_vel, joints: [shoulder, elbow]}
  - {type: local_position, a: {site: fingertip}, b: {body: target}, axes: [x, z]}
  - {type: local_position, a: {body: target}, b: {body: world}, axes: [x, z]}
action: {actuators: [shoulder_motor, elbow_motor], scaling: raw}   # N m, the command's units
reward:
  - {type: distance, a: {site: fingertip}, b: {site: target}, weight: -1.0}
  - {type: control_cost, weight: -0.01}
termination: {non_finite: true, mujoco_warnings: true}
reset:
  initial_qpos: {shoulder: 1.5707963267948966}   # hanging down
  qpos_noise: 0.1
  qvel_noise: 0.1
  targets:
    - {mocap_body: target, low: [-0.55, 0, 0.05], high: [0.55, 0, 0.55], norm_range: [0.25, 0.55]}
expert: reacher_jacobian_pd
degraded: {noise_std: 0.5, gain_scale: 0.3, delay_steps: 3, random_prob: 0.3}
# the imperfect demonstrator: 76.0 normalised over 30 episodes (sim_reference_returns arm 30), the
# failing one 28.0
imperfect: {noise_std: 0.4, random_prob: 0.2}
failing: {noise_std: 0.6, random_prob: 0.6}
reference_returns: {expert: -22.5559, random: -180.3246}   # sim_reference_returns arm 50 1000
robot:
  frames:
    - {frame_id: base_link, child_frame_id: fingertip, site: fingertip}
    - {frame_id: base_link, child_frame_id: target, body: target}
  command: {topic: /arm_controller/command, type: std_msgs/Float64MultiArray}
  data_spec: data_spec.yaml
