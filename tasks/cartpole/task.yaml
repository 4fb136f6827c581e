# Cart-pole swing-up and balance: the pole starts hanging down (hinge = pi); keep it upright
# (hinge = 0) with the cart near the middle of the rail. Leaving |x| <= 2.4 ends the episode.
name: cartpole
model: model.xml
frame_skip: 2            # 0.02 s control period (50 Hz)
max_episode_steps: 400   # 8 s
observation:
  - {type: joint_pos, joints: [slider]}
  - {type: joint_pos, joints: [hinge], cos_sin: true}
  - {type: joint_vel, joints: [slider, hinge]}
action: {actuators: [force], scaling: normalized}
reward:
  - {type: upright, body: pole, axis: z, weight: 1.0}
  - {type: joint_angle_cost, joint: slider, target: 0.0, weight: -0.05}
  - {type: control_cost, weight: -0.01}
termination:
  healthy:
    - {joint: slider, range: [-2.4, 2.4]}
  non_finite: true
  mujoco_warnings: true
reset:
  initial_qpos: {hinge: 3.141592653589793}
  qpos_noise: 0.1
  qvel_noise: 0.1
expert: cartpole_swingup
degraded: {noise_std: 0.3, gain_scale: 0.5, delay_steps: 2, random_prob: 0.2}
# the imperfect demonstrator (imperfect_* regimes): 82.9 normalised over 30 episodes
# (sim_reference_returns cartpole 30), 10-30 % below the expert
imperfect: {noise_std: 0.4, random_prob: 0.15}
# the failing demonstrator (failing_* regimes): 31.5 normalised over 30 episodes
# (sim_reference_returns cartpole 30), its mistakes fail the task
failing: {noise_std: 0.6, random_prob: 0.6}
# measured with: sim_reference_returns cartpole 50 1000 (mean over seeds 1000..1049)
reference_returns: {expert: 280.5876, random: -249.4644}
