<!-- Closed-loop evaluation through ROS: the simulator in lockstep with sim time, the policy
     server serving a model, and the evaluator, which collects `episodes` episode results,
     prints the score table, writes `output` (CSV) and ends the launch. Episode i uses seed
     seed + i, exactly like `adr_evaluate -\-seed`, so the two scores agree. Example:
       roslaunch adr_imitation evaluate.launch model:=/data/pendulum.adr task:=pendulum
     Any other policy node (docs/simulator.md, "The lockstep contract"): policy_server:=false
     starts no server, and that node answers the simulator's observations, e.g.
       roslaunch adr_imitation evaluate.launch policy_server:=false &
       rosrun adr_imitation python_policy_node.py
     (with policy_server true, `model` is required; without one the evaluator gives up after
     its timeout, 120 s without an episode)
     Every node starts from its documented defaults: the parameters an earlier session left
     under its name on the master are deleted first (clear_params), and the server loads
     config/policy_server_template.yaml (`server_params` overrides it) with one answer per
     observation.
     Watching: rviz:=true runs the simulator in real time (realtime:=false keeps lockstep),
     publishes tf and markers, and keeps the launch up until rviz is closed; the scores are
     printed when the episodes end. Lockstep, not real time, is what gives the same returns as
     `adr_evaluate`. -->
<launch>
  <arg name="model" default=""/>
  <arg name="policy_server" default="true"/>
  <arg name="task" default="pendulum"/>
  <arg name="episodes" default="10"/>
  <arg name="seed" default="900000"/>
  <arg name="output" default=""/>
  <arg name="label" default="policy"/>
  <!-- a robot's command topic (e.g. cmd_vel for mobile_base): the server answers there, in the
       type of the model's action, instead of with adr_imitation/Action -->
  <arg name="command_topic" default=""/>
  <!-- the first episode waits for this many subscribers of the episode results: the evaluator,
       plus a recorder started beside it (rosbag record of the run) -->
  <arg name="result_subscribers" default="1"/>
  <!-- realtime: simulated seconds per wall second -->
  <arg name="real_time_factor" default="1.0"/>
  <!-- tf and markers for rviz cost throughput; turn them on to watch (tf_every:=1) -->
  <arg name="rviz" default="false"/>
  <arg name="tf_every" default="$(eval 1 if arg('rviz') else 0)"/>
  <arg name="markers_every" default="$(eval 1 if arg('rviz') else 0)"/>
  <arg name="realtime" default="$(arg rviz)"/>
  <arg name="server_params" default="$(find adr_imitation)/config/policy_server_template.yaml"/>
  <!-- use_nodelets: the simulator, the server and the evaluator as nodelets in one process
       (docs/nodelets.md); manager: load them into that running manager instead of starting
       one -->
  <arg name="use_nodelets" default="false"/>
  <arg name="manager" default=""/>
  <arg name="own_manager"
       value="$(eval str(arg('use_nodelets')).lower() in ('true', '1') and not arg('manager'))"/>
  <arg name="manager_name" value="$(eval arg('manager') or 'adr_nodelet_manager')"/>

  <param name="/use_sim_time" value="true"/>
  <!-- the parameters of each node, read the same by the node and by the nodelet -->
  <group ns="adr_sim">
    <rosparam command="load" file="$(find adr_imitation)/config/sim_node.yaml"/>
    <param name="task" value="$(arg task)"/>
    <param name="mode" value="$(eval 'realtime' if arg('realtime') else 'lockstep')"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="max_episodes" value="$(arg episodes)"/>
    <!-- the first episode waits for the evaluator's subscription: no result is lost -->
    <param name="wait_for_result_subscribers" value="$(arg result_subscribers)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="behaviour_label" value="$(arg label)"/>
    <param name="tf_every" value="$(arg tf_every)"/>
    <param name="markers_every" value="$(arg markers_every)"/>
  </group>
  <group ns="policy_server" if="$(arg policy_server)">
    <rosparam command="load" file="$(arg server_params)"/>
    <param name="model_path" value="$(arg model)"/>
    <!-- the score is the named model's: a trainer's announcement does not replace it -->
    <param name="follow_model_updates" value="false"/>
    <!-- one answer per observation: the Action message (the simulator matches its stamp), or
         the robot's own command -->
    <param name="publish_command" value="$(eval bool(arg('command_topic')))"/>
    <param name="publish_action" value="$(eval not arg('command_topic'))"/>
    <param if="$(eval bool(arg('command_topic')))" name="command_topic"
           value="$(arg command_topic)"/>
  </group>
  <group ns="adr_evaluator">
    <param name="episodes" value="$(arg episodes)"/>
    <param name="output" value="$(arg output)"/>
    <param name="label" value="$(arg label)"/>
    <!-- a success ends the launch like Ctrl-C (no "REQUIRED process has died" banner); not in
         a manager of the user's (manager:=), whose roslaunch is not this one, nor while rviz
         shows the run -->
    <param name="end_launch" value="$(eval not arg('manager') and not arg('rviz'))"/>
  </group>

  <node if="$(arg own_manager)" pkg="nodelet" type="nodelet" name="$(arg manager_name)"
        args="manager" output="screen" required="true"/>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="adr_sim"/>
    <arg name="executable" value="sim_node"/>
    <arg name="nodelet" value="SimNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="$(arg manager_name)"/>
    <arg name="output" value="log"/>
    <arg name="clear_params" value="true"/>
  </include>
  <include if="$(arg policy_server)" file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="policy_server"/>
    <arg name="executable" value="policy_server_node"/>
    <arg name="nodelet" value="PolicyServerNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="$(arg manager_name)"/>
    <arg name="output" value="log"/>
    <arg name="clear_params" value="true"/>
  </include>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="adr_evaluator"/>
    <arg name="executable" value="evaluator_node"/>
    <arg name="nodelet" value="EvaluatorNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="$(arg manager_name)"/>
    <arg name="output" value="screen"/>
    <arg name="required" value="$(eval not arg('rviz'))"/>
    <arg name="inline_callbacks" value="false"/>
    <arg name="clear_params" value="true"/>
  </include>
  <!-- closing rviz ends the launch -->
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" required="true"
        args="-d $(find adr_imitation)/config/sim.rviz"/>
</launch>
