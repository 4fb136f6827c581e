<!-- The whole product in one roslaunch, for a chosen task: the pipeline node collects a
     demonstration and a suboptimal bag, asks the trainer node to train on them, waits until the
     policy server (hot-loading from the trainer's ~model_updates) serves the new model, then
     starts the paused lockstep simulator; the evaluator scores `episodes` episodes, writes
     `output_dir`/scores.csv and ends the launch. Example:
       roslaunch adr_imitation pipeline.launch task:=cartpole output_dir:=/tmp/cartpole
     For several algorithms and seeds with a score table and plots use scripts/run_pipeline.sh.
     use_nodelets:=true runs the simulator, the server and the evaluator as nodelets in one
     manager (docs/nodelets.md); the trainer and the pipeline node stay nodes.
     Every node starts from its documented defaults: parameters an earlier session left under
     its name on the master are deleted first (clear_params), and the server loads
     config/policy_server_template.yaml. -->
<launch>
  <arg name="task" default="pendulum"/>
  <arg name="output_dir" default="/tmp/adr_pipeline"/>
  <arg name="demo_episodes" default="5"/>
  <arg name="suboptimal_behaviour" default="mixture"/>
  <arg name="suboptimal_episodes" default="40"/>
  <arg name="preset" default="default"/>
  <!-- e.g. "[algorithm=bc_top, seed=3]" -->
  <arg name="config_overrides" default="[]"/>
  <arg name="episodes" default="10"/>
  <arg name="seed" default="900000"/>
  <arg name="rviz" default="false"/>
  <!-- the rostest runs its own scorer and keeps the launch up without the evaluator -->
  <arg name="evaluator" default="true"/>
  <arg name="pipeline_seed" default="1"/>
  <arg name="use_nodelets" default="false"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="adr_imitation" type="trainer_node" name="adr_trainer" output="screen"
        clear_params="true">
    <param name="preset" value="$(arg preset)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>
  <!-- the parameters of the server, the simulator and the evaluator, read the same by the
       nodes and by the nodelets -->
  <group ns="policy_server">
    <rosparam command="load" file="$(find adr_imitation)/config/policy_server_template.yaml"/>
    <param name="model_updates_topic" value="/adr_trainer/model_updates"/>
    <param name="publish_command" value="false"/>
  </group>
  <group ns="adr_sim">
    <rosparam command="load" file="$(find adr_imitation)/config/sim_node.yaml"/>
    <param name="task" value="$(arg task)"/>
    <param name="mode" value="lockstep"/>
    <param name="start_paused" value="true"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="max_episodes" value="$(arg episodes)"/>
    <!-- the first episode waits for the evaluator's subscription: no result is lost -->
    <param name="wait_for_result_subscribers" value="1"/>
    <param name="tf_every" value="$(eval 1 if arg('rviz') else 0)"/>
    <param name="markers_every" value="$(eval 10 if arg('rviz') else 0)"/>
  </group>
  <group ns="adr_evaluator">
    <param name="episodes" value="$(arg episodes)"/>
    <param name="output" value="$(arg output_dir)/scores.csv"/>
    <param name="label" value="$(arg task)"/>
    <!-- collection and training come first -->
    <param name="timeout" value="3600"/>
    <!-- a success ends the launch like Ctrl-C (no "REQUIRED process has died" banner) -->
    <param name="end_launch" value="true"/>
  </group>
  <node if="$(arg use_nodelets)" pkg="nodelet" type="nodelet" name="adr_nodelet_manager"
        args="manager" output="screen" required="true"/>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="policy_server"/>
    <arg name="executable" value="policy_server_node"/>
    <arg name="nodelet" value="PolicyServerNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="adr_nodelet_manager"/>
    <arg name="output" value="screen"/>
    <arg name="clear_params" value="true"/>
  </include>
  <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="adr_sim"/>
    <arg name="executable" value="sim_node"/>
    <arg name="nodelet" value="SimNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="adr_nodelet_manager"/>
    <arg name="output" value="log"/>
    <arg name="clear_params" value="true"/>
  </include>
  <include if="$(arg evaluator)" file="$(find adr_imitation)/launch/include/runtime_node.launch">
    <arg name="name" value="adr_evaluator"/>
    <arg name="executable" value="evaluator_node"/>
    <arg name="nodelet" value="EvaluatorNodelet"/>
    <arg name="use_nodelets" value="$(arg use_nodelets)"/>
    <arg name="manager" value="adr_nodelet_manager"/>
    <arg name="output" value="screen"/>
    <arg name="required" value="true"/>
    <arg name="inline_callbacks" value="false"/>
    <arg name="clear_params" value="true"/>
  </include>
  <node pkg="adr_imitation" type="pipeline_node" name="adr_pipeline" output="screen"
        required="true" clear_params="true">
    <param name="task" value="$(arg task)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="demo_episodes" value="$(arg demo_episodes)"/>
    <param name="suboptimal_behaviour" value="$(arg suboptimal_behaviour)"/>
    <param name="suboptimal_episodes" value="$(arg suboptimal_episodes)"/>
    <param name="seed" value="$(arg pipeline_seed)"/>
    <rosparam param="config_overrides" subst_value="true">$(arg config_overrides)</rosparam>
    <param name="timeout" value="600"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find adr_imitation)/config/sim.rviz"/>
</launch>
