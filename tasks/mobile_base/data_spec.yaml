# The mobile base's bags as a real robot's: only its standard topics (episodes at the simulator's
# episode markers). The composed vector equals the task's in-process observation.
observation:
  - {topic: /odom, type: nav_msgs/Odometry, fields: [linear.x, angular.z]}   # the trigger
  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 12}
  - {type: tf2_msgs/TFMessage, target_frame: base_link, source_frame: goal,
     fields: [translation.x, translation.y]}
action: {topic: /cmd_vel, type: geometry_msgs/Twist, fields: [linear.x, angular.z]}
max_slop: 0.03
episodes: {split: topic, topic: /adr/episode_result}
reward: {source: episode_return}
