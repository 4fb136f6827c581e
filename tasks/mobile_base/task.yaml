# A differential-drive mobile base that publishes like a real one: nav_msgs/Odometry on /odom,
# sensor_msgs/LaserScan on /scan (36 rays), sensor_msgs/Imu on /imu, tf odom -> base_link ->
# laser and odom -> goal, commanded by geometry_msgs/Twist on /cmd_vel. It must reach a goal
# drawn at random 3.5-4 m ahead, past three cylinders placed at random between, at every reset.
# The observation below is exactly what data_spec.yaml composes from those topics (the goal from
# the tf lookup base_link <- goal, the twist from /odom, twelve 30-degree sectors of /scan).
name: mobile_base
model: model.xml
frame_skip: 10           # 0.05 s control period (20 Hz)
max_episode_steps: 200   # 10 s
observation:
  - {type: local_velocity, bodies: [base], components: [linear.x, angular.z]}
  - {type: rangefinders, sensors: [ray00, ray01, ray02, ray03, ray04, ray05, ray06, ray07, ray08, ray09, ray10, ray11, ray12, ray13, ray14, ray15, ray16, ray17, ray18, ray19, ray20, ray21, ray22, ray23, ray24, ray25, ray26, ray27, ray28, ray29, ray30, ray31, ray32, ray33, ray34, ray35],
     sectors: 12, range: [0.05, 3.0]}
  - {type: local_position, a: {body: goal}, b: {body: base}, axes: [x, y]}
action: {actuators: [forward, turn], scaling: raw}   # m/s, rad/s: the Twist's own units
reward:
  - {type: distance, a: {body: base}, b: {body: goal}, weight: -1.0}
  - {type: control_cost, weight: -0.01}
termination: {non_finite: true, mujoco_warnings: true}
reset:
  qpos_noise: 0.05
  targets:
    - {mocap_body: goal, low: [1.8, -1.2, 0.1], high: [2.5, 1.2, 0.1]}
    - {mocap_body: obstacle0, low: [-0.6, -0.9, 0.2], high: [1.2, 0.9, 0.2]}
    - {mocap_body: obstacle1, low: [-0.6, -0.9, 0.2], high: [1.2, 0.9, 0.2]}
    - {mocap_body: obstacle2, low: [-0.6, -0.9, 0.2], high: [1.2, 0.9, 0.2]}
expert: mobile_base_navigation
degraded: {noise_std: 0.3, gain_scale: 0.4, delay_steps: 2, random_prob: 0.3}
# the imperfect demonstrator: 83.8 normalised over 30 episodes (sim_reference_returns
# mobile_base 30), the failing one 37.7
imperfect: {noise_std: 0.3, random_prob: 0.15}
failing: {noise_std: 0.5, random_prob: 0.6}
reference_returns: {expert: -313.1389, random: -743.8589}   # sim_reference_returns mobile_base 50 1000
robot:
  odometry: {topic: /odom, body: base, frame_id: odom, child_frame_id: base_link}
  imu: {topic: /imu, frame_id: base_link, gyro: imu_gyro, accelerometer: imu_accelerometer,
        orientation: imu_orientation}
  laser_scan:
    topic: /scan
    frame_id: laser
    sensors: [ray00, ray01, ray02, ray03, ray04, ray05, ray06, ray07, ray08, ray09, ray10, ray11, ray12, ray13, ray14, ray15, ray16, ray17, ray18, ray19, ray20, ray21, ray22, ray23, ray24, ray25, ray26, ray27, ray28, ray29, ray30, ray31, ray32, ray33, ray34, ray35]
    angle_min: -3.141592653589793
    angle_increment: 0.17453292519943295
    range: [0.05, 3.0]
  frames:
    - {frame_id: base_link, child_frame_id: laser, site: laser, static: true}
    - {frame_id: odom, child_frame_id: goal, body: goal}
  command: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
  data_spec: data_spec.yaml
