<!-- The MuJoCo simulator node. Example:
       roslaunch adr_imitation sim.launch task:=cartpole mode:=realtime rviz:=true
     use_nodelets:=true runs it as a nodelet in a manager of its own, or with manager:=NAME in
     that running manager (docs/nodelets.md). -->
<launch>
  <arg name="task" default="pendulum"/>
  <arg name="mode" default="lockstep"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="false"/>
  <arg name="use_nodelets" default="false"/>
  <arg name="manager" default=""/>
  <!-- mode realtime: the loop SCHED_FIFO at this priority, memory locked (1-99; 0: off) -->
  <arg name="realtime_priority" default="0"/>
  <arg name="own_manager"
       value="$(eval str(arg('use_nodelets')).lower() in ('true', '1') and not arg('manager'))"/>
  <arg name="manager_name" value="$(eval arg('manager') or 'adr_nodelet_manager')"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <!-- the parameters, read the same by the node and by the nodelet -->
  <group ns="adr_sim">
    <rosparam command="load" file="$(find adr_imitation)/config/sim_node.yaml"/>
    <param name="task" value="$(arg task)"/>
    <param name="mode" value="$(arg mode)"/>
    <param if="$(eval int(arg('realtime_priority')) > 0)" name="realtime_priority"
           value="$(arg realtime_priority)"/>
  </group>
  <node if="$(arg own_manager)" pkg="nodelet" type="nodelet" name="$(arg manager_name)"
        args="manager" output="screen" required="true"/>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="adr_sim"/>
    <arg name="executable" value="sim_node"/>
    <arg name="nodelet" value="SimNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="$(arg manager_name)"/>
    <arg name="output" value="screen"/>
    <arg name="required" value="true"/>
    <!-- nothing an earlier session left under the node's name applies -->
    <arg name="clear_params" value="true"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find adr_imitation)/config/sim.rviz"/>
</launch>
