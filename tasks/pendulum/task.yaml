# Pendulum swing-up: start hanging down (hinge = pi), swing up and balance upright (hinge = 0).
# The motor is too weak (2.5 N m) to lift the bob (4.9 N m at horizontal) directly.
name: pendulum
model: model.xml
frame_skip: 2            # 0.02 s control period (50 Hz)
max_episode_steps: 300   # 6 s
observation:
  - {type: joint_pos, joints: [hinge], cos_sin: true}   # cos, sin
  - {type: joint_vel, joints: [hinge]}
action: {actuators: [torque], scaling: normalized}
reward:
  - {type: upright, body: pole, axis: z, weight: 1.0}   # cos(hinge)
  - {type: joint_velocity_cost, joint: hinge, weight: -0.01}
  - {type: control_cost, weight: -0.01}
termination: {non_finite: true, mujoco_warnings: true}
reset:
  initial_qpos: {hinge: 3.141592653589793}
  qpos_noise: 0.2
  qvel_noise: 0.2
expert: pendulum_swingup
degraded: {noise_std: 0.3, gain_scale: 0.3, delay_steps: 2, random_prob: 0.5}
# the imperfect demonstrator (imperfect_* regimes): 80.2 normalised over 30 episodes
# (sim_reference_returns pendulum 30), 10-30 % below the expert
imperfect: {noise_std: 0.3, random_prob: 0.3}
# the failing demonstrator (failing_* regimes): 37.7 normalised over 30 episodes
# (sim_reference_returns pendulum 30), its mistakes fail the task
failing: {noise_std: 0.6, random_prob: 0.6}
# measured with: sim_reference_returns pendulum 50 1000 (mean over seeds 1000..1049)
reference_returns: {expert: 167.9181, random: -296.4446}
