# The arm's bags as a real arm's: /joint_states, the tf frames and the group command only
# (episodes at the simulator's episode markers). The composed vector equals the task's
# in-process observation.
observation:
  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [shoulder, elbow]}   # trigger
  - {type: tf2_msgs/TFMessage, target_frame: target, source_frame: fingertip,
     fields: [translation.x, translation.z]}
  - {type: tf2_msgs/TFMessage, target_frame: base_link, source_frame: target,
     fields: [translation.x, translation.z]}
action: {topic: /arm_controller/command, type: std_msgs/Float64MultiArray}
max_slop: 0.01
episodes: {split: topic, topic: /adr/episode_result}
reward: {source: episode_return}
