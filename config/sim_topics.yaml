# Topic names used by the simulator node and by bags written with `collect` (the node's names
# are relative to its namespace; in bags they are absolute). All remappable.
observation: /adr/observation        # adr_imitation/Observation  (Header + float64[] data)
action: /adr/action                  # adr_imitation/Action       (Header, observation_stamp, data)
command: /adr/command                # std_msgs/Float64MultiArray (ros_control group command)
episode_result: /adr/episode_result  # adr_imitation/EpisodeResult
joint_states: /joint_states          # sensor_msgs/JointState (hinge and slide joints)
tf: /tf                              # tf2_msgs/TFMessage: world -> every body (child = body name)
markers: /adr/sim/markers            # visualization_msgs/MarkerArray, frame world, ns "geoms"
real_time_factor: /adr/sim/real_time_factor  # std_msgs/Float64 (realtime mode only)
clock: /clock                        # rosgraph_msgs/Clock (when /use_sim_time is true)
# Services of the node (name adr_sim): /adr_sim/reset (adr_imitation/Reset),
# /adr_sim/pause, /adr_sim/unpause (std_srvs/Trigger), /adr_sim/step (adr_imitation/Step).
