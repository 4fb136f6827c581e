# Planar 2-link reacher in a vertical plane: bring the fingertip to a target drawn at random in
# the reachable annulus above the shoulder (z > 0.05) at every reset, against gravity.
name: reacher
model: model.xml
frame_skip: 4            # 0.02 s control period (50 Hz)
max_episode_steps: 200   # 4 s
observation:
  - {type: joint_pos, joints: [shoulder, elbow], cos_sin: true}
  - {type: joint_vel, joints: [shoulder, elbow]}
  - {type: difference, a: {site: fingertip}, b: {site: target}}
  - {type: site_pos, sites: [target]}
action: {actuators: [shoulder_motor, elbow_motor], scaling: normalized}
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
# the imperfect demonstrator (imperfect_* regimes): 78.9 normalised over 30 episodes
# (sim_reference_returns reacher 30), 10-30 % below the expert
imperfect: {noise_std: 0.6, random_prob: 0.25}
# the failing demonstrator (failing_* regimes): 42.7 normalised over 30 episodes
# (sim_reference_returns reacher 30), its mistakes fail the task
failing: {noise_std: 0.6, random_prob: 0.6}
# measured with: sim_reference_returns reacher 50 1000 (mean over seeds 1000..1049)
reference_returns: {expert: -14.4555, random: -151.6064}
