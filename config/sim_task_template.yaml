# A commented task file: how to turn any MJCF model into an environment without C++.
# Names (joints, actuators, sensors, bodies, sites) are checked against the model; an unknown
# one is an error naming it, as is any unknown key.
name: my_robot
model: my_robot.xml            # MJCF, relative to this file (or absolute)
frame_skip: 4                  # physics steps per control step (control period = 4 * timestep)
max_episode_steps: 500         # truncation ("truncated")

# Observation: terms concatenated in this order.
observation:
  - {type: joint_pos, joints: [hip, knee], cos_sin: false}  # qpos; cos_sin: cos, sin per hinge
  - {type: joint_vel, joints: [hip, knee], clip: [-10, 10]} # qvel, optionally clipped
  - {type: actuator, actuators: [hip_motor], field: force}  # field: ctrl, force, length, velocity
  - {type: sensor, sensors: [imu_gyro]}                     # sensordata of each sensor
  - {type: body_pos, bodies: [torso]}                       # world position (3)
  - {type: body_quat, bodies: [torso]}                      # world orientation w x y z (4)
  - {type: body_linvel, bodies: [torso]}                    # world linear velocity (3)
  - {type: body_angvel, bodies: [torso]}                    # world angular velocity (3)
  - {type: site_pos, sites: [foot]}                         # (3)
  - {type: site_quat, sites: [foot]}                        # (4)
  - {type: difference, a: {site: foot}, b: {body: target}}  # position of a minus b (3)
  # where a is in b's frame, the axes chosen (a tf lookup b <- a gives the same)
  - {type: local_position, a: {body: target}, b: {body: torso}, axes: [x, y]}
  # a body's velocity in its own frame (an Odometry's twist), components chosen
  - {type: local_velocity, bodies: [torso], components: [linear.x, angular.z]}
  # rangefinder sensors as a LaserScan carries them and a data spec's `sectors` reduces them
  # (float32, no hit = range max, clamped to `range`, the minimum of each sector; 0 = per ray)
  - {type: rangefinders, sensors: [ray00, ray01, ray02, ray03], sectors: 2, range: [0.05, 3.0]}

# Action: the actuators in order (default: all, model order). normalized: each entry in [-1, 1]
# is mapped linearly onto the actuator's ctrlrange (needs one); raw: ctrl values, clipped to it.
# Recorded actions (bags, EpisodeResult) are always in this convention.
action: {actuators: [hip_motor, knee_motor], scaling: normalized}

# Reward: sum of weight * term. Cost terms are non-negative, so give them negative weights.
reward:
  - {type: forward_velocity, body: torso, axis: x, weight: 1.0}  # d(x)/dt over the control step
  - {type: alive, weight: 1.0}                                   # 1 per step
  - {type: control_cost, weight: -0.001}                         # |action|^2
  - {type: distance, a: {site: foot}, b: {body: target}, weight: -1.0}
  - {type: upright, body: torso, axis: z, weight: 0.5}           # body z axis . world z
  - {type: joint_angle_cost, joint: hip, target: 0.0, weight: -0.1}  # (q - target)^2, wrapped
  - {type: joint_velocity_cost, joint: hip, weight: -0.01}           # qvel^2

# Termination ("unhealthy", "non_finite", "mujoco_warning").
termination:
  healthy:                                  # all must hold
    - {joint: hip, range: [-1.5, 1.5]}
    - {body: torso, height: [0.7, 2.0]}     # world z of the body
    - {body: torso, angle: [0.0, 1.0], axis: z}  # tilt of the body's z axis from world z (rad)
  non_finite: true                          # NaN/Inf in state, observation or reward
  mujoco_warnings: true                     # MuJoCo's bad qpos/qvel/qacc (it resets the state)

# Reset: the model's qpos0 and zero velocities, then these.
reset:
  initial_qpos: {knee: -0.5}                # hinge/slide joints by name
  initial_qvel: {hip: 0.0}
  qpos_noise: 0.01                          # uniform +- on every hinge/slide position
  qvel_noise: 0.01                          # uniform +- on every velocity
  targets:                                  # per-episode random targets
    - {mocap_body: target, low: [0.2, -0.2, 0.0], high: [0.6, 0.2, 0.3], norm_range: [0.3, 0.6]}
    - {joints: [target_x], low: [-0.5], high: [0.5]}

# Optional: a scripted expert (built-in tasks only), the parameters of the perturbed experts
# (the degraded behaviour, the imperfect demonstrator, the failing demonstrator; same keys), and
# the reference returns that define normalised scores 100 * (R - random) / (expert - random).
# expert: pendulum_swingup
# degraded: {noise_std: 0.3, gain_scale: 0.5, delay_steps: 2, random_prob: 0.2}
# imperfect: {noise_std: 0.2, random_prob: 0.05}
# failing: {noise_std: 0.6, random_prob: 0.6}
# reference_returns: {expert: 100.0, random: -50.0}

# Optional: publish like a real robot (tasks/mobile_base, tasks/arm). The simulator node and
# `collect` then also publish (and write) these standard topics, the robot's frames on /tf and
# /tf_static instead of the world -> body frames, and take the command on its own topic; the
# data spec named here reads only those topics, and composes exactly the observation above when
# the terms are chosen to match (test/sim/robot_topics_test.cpp checks the built-in ones).
robot:
  odometry: {topic: /odom, body: base, frame_id: odom, child_frame_id: base_link}  # + tf
  imu: {topic: /imu, frame_id: base_link, gyro: imu_gyro, accelerometer: imu_acc,
        orientation: imu_quat}                             # sensors; each optional
  laser_scan: {topic: /scan, frame_id: laser, sensors: [ray00, ray01], angle_min: -3.14159,
               angle_increment: 0.17453, range: [0.05, 3.0]}
  frames:                                                  # child at the pose of a body/site
    - {frame_id: base_link, child_frame_id: laser, site: laser, static: true}  # /tf_static
    - {frame_id: odom, child_frame_id: goal, body: goal}   # every step, in the world (odom)
  command: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
           # or {topic: /arm_controller/command, type: std_msgs/Float64MultiArray}
  data_spec: data_spec.yaml                                # relative to this file
