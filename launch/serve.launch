<!-- The policy server. Examples:
       roslaunch adr_imitation serve.launch model:=/path/to/model.adr
       roslaunch adr_imitation serve.launch model:=/path/to/model.adr sim:=true task:=pendulum
     Hot reload:  rosservice call /policy_server/load_policy "path: '/path/to/new.adr'"
     Live limits: rosrun dynamic_reconfigure dynparam set /policy_server max_action_change 0.05
     Watch:       rostopic echo /policy_server/ood ; rostopic echo /diagnostics
     Namespaces:  ROS_NAMESPACE=robot1 roslaunch adr_imitation serve.launch model:=...
                  (every topic, the data spec's included, resolves under /robot1)
     A failed start (bad parameter, missing or corrupt model) stops the required server with
     exit code 1 and roslaunch with it; roslaunch itself exits 0, so a script waits for the
     latched /policy_server/active_model instead.
     Nodelets:    use_nodelets:=true runs the server as a nodelet in a manager of its own;
                  add manager:=/my_driver_manager to load it into a running one (docs/nodelets.md).
     Your robot:  command_topic:=/cmd_vel (or /arm_controller/command, ...) publishes the
                  commands, in the type of the model's action (geometry_msgs/Twist,
                  trajectory_msgs/JointTrajectory, std_msgs/Float64MultiArray, ...: the data
                  spec's), where your controller reads them (docs/own_robot.md).
     Parameters:  config/policy_server_template.yaml (the manual). -->
<launch>
  <arg name="model" default=""/>
  <arg name="params" default="$(find adr_imitation)/config/policy_server_template.yaml"/>
  <!-- also start the simulator (lockstep, sim time) for closed-loop runs -->
  <arg name="sim" default="false"/>
  <arg name="task" default="pendulum"/>
  <!-- the server's outputs on your controller's topics (empty: the template's adr/command and
       adr/action), e.g. command_topic:=/joint_group_position_controller/command -->
  <arg name="command_topic" default=""/>
  <arg name="action_topic" default=""/>
  <arg name="use_nodelets" default="false"/>
  <arg name="manager" default=""/>
  <!-- the act path SCHED_FIFO at this priority, memory locked (1-99; 0: the params file's) -->
  <arg name="realtime_priority" default="0"/>
  <arg name="own_manager"
       value="$(eval str(arg('use_nodelets')).lower() in ('true', '1') and not arg('manager'))"/>
  <arg name="manager_name" value="$(eval arg('manager') or 'adr_nodelet_manager')"/>
  <!-- the parameters, read the same by the node and by the nodelet -->
  <group ns="policy_server">
    <rosparam command="load" file="$(arg params)"/>
    <param name="model_path" value="$(arg model)"/>
    <param if="$(eval arg('command_topic') != '')" name="command_topic"
           value="$(arg command_topic)"/>
    <param if="$(eval arg('action_topic') != '')" name="action_topic" value="$(arg action_topic)"/>
    <param if="$(eval int(arg('realtime_priority')) > 0)" name="realtime_priority"
           value="$(arg realtime_priority)"/>
  </group>
  <node if="$(arg own_manager)" pkg="nodelet" type="nodelet" name="$(arg manager_name)"
        args="manager" output="screen" required="true"/>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="policy_server"/>
    <arg name="executable" value="policy_server_node"/>
    <arg name="nodelet" value="PolicyServerNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="$(arg manager_name)"/>
    <arg name="output" value="screen"/>
    <arg name="required" value="true"/>
    <!-- nothing an earlier session left under the node's name applies -->
    <arg name="clear_params" value="true"/>
  </include>
  <include if="$(arg sim)" file="$(find adr_imitation)/launch/sim.launch">
    <arg name="task" value="$(arg task)"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <!-- the same manager (started above, or the user's) -->
    <arg name="manager" value="$(arg manager_name)"/>
  </include>
</launch>
