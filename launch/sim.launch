<!-- The MuJoCo simulator node. Example:
       roslaunch adr_imitation sim.launch task:=cartpole mode:=realtime rviz:=true -->
<launch>
  <arg name="task" default="pendulum"/>
  <arg name="mode" default="lockstep"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="false"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="adr_imitation" type="sim_node" name="adr_sim" output="screen" required="true">
    <rosparam command="load" file="$(find adr_imitation)/config/sim_node.yaml"/>
    <param name="task" value="$(arg task)"/>
    <param name="mode" value="$(arg mode)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find adr_imitation)/config/sim.rviz"/>
</launch>
