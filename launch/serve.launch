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
     Parameters:  config/policy_server_template.yaml (the manual). -->
<launch>
  <arg name="model" default=""/>
  <arg name="params" default="$(find adr_imitation)/config/policy_server_template.yaml"/>
  <!-- also start the simulator (lockstep, sim time) for closed-loop runs -->
  <arg name="sim" default="false"/>
  <arg name="task" default="pendulum"/>
  <node pkg="adr_imitation" type="policy_server_node" name="policy_server" output="screen"
        required="true">
    <rosparam command="load" file="$(arg params)"/>
    <param name="model_path" value="$(arg model)"/>
  </node>
  <include if="$(arg sim)" file="$(find adr_imitation)/launch/sim.launch">
    <arg name="task" value="$(arg task)"/>
  </include>
</launch>
