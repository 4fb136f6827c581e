<!-- Collect a demonstration bag and a suboptimal bag for a task from the simulator with
     scripted behaviours (the `collect` tool runs the simulator in-process at full speed and
     writes the bags with the rosbag C++ API; no other node is needed). output_dir must exist.
     Example:
       roslaunch adr_imitation collect.launch task:=cartpole output_dir:=/data/cartpole -->
<launch>
  <arg name="task" default="pendulum"/>
  <arg name="output_dir" default="$(env HOME)/.ros/adr_bags"/>
  <arg name="demo_behaviour" default="noisy_expert"/>
  <arg name="demo_episodes" default="5"/>
  <arg name="suboptimal_behaviour" default="mixture"/>
  <arg name="suboptimal_episodes" default="40"/>
  <arg name="seed" default="1"/>
  <!-- the suboptimal bag's episodes use other seeds than the demonstrations' -->
  <arg name="suboptimal_seed" default="$(eval arg('seed') + 50000)"/>

  <node pkg="adr_imitation" type="collect" name="collect_demonstrations" output="screen"
        args="--task $(arg task) --behaviour $(arg demo_behaviour) --episodes $(arg demo_episodes)
              --seed $(arg seed) --output $(arg output_dir)/$(arg task)_demo.bag"/>
  <node pkg="adr_imitation" type="collect" name="collect_suboptimal" output="screen"
        args="--task $(arg task) --behaviour $(arg suboptimal_behaviour)
              --episodes $(arg suboptimal_episodes) --seed $(arg suboptimal_seed)
              --output $(arg output_dir)/$(arg task)_suboptimal.bag"/>
</launch>
