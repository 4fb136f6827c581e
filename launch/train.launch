<!-- The offline trainer node. Retrain with e.g.
       rosservice call /adr_trainer/retrain "{demonstration_bags: [/data/demo.bag],
         suboptimal_bags: [/data/logs.bag], output_path: /data/model.adr}"
     watch  rostopic echo /adr_trainer/progress  and  rostopic echo /adr_trainer/model_updates
     (the policy server listens to the latter), cancel with  rosservice call /adr_trainer/cancel -->
<launch>
  <!-- data spec (config/data_spec_template.yaml); empty = the simulator's bags -->
  <arg name="data_spec" default=""/>
  <!-- training config (config/training_template.yaml); empty = the preset alone -->
  <arg name="config" default=""/>
  <arg name="preset" default="default"/>
  <arg name="output_dir" default="$(env HOME)/.ros/adr_models"/>
  <arg name="progress_rate" default="2.0"/>

  <node pkg="adr_imitation" type="trainer_node" name="adr_trainer" output="screen">
    <param name="data_spec" value="$(arg data_spec)"/>
    <param name="config" value="$(arg config)"/>
    <param name="preset" value="$(arg preset)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="progress_rate" value="$(arg progress_rate)"/>
    <!-- hyperparameters applied after the config file, e.g. ["algorithm=bc_demo", "seed=3"] -->
    <rosparam param="config_overrides">[]</rosparam>
    <!-- bags used when a request gives none -->
    <rosparam param="demonstration_bags">[]</rosparam>
    <rosparam param="suboptimal_bags">[]</rosparam>
  </node>
</launch>
