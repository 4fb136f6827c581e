<!-- One of the package's runtime nodes, as its executable or as a nodelet in `manager` (its
     parameters are set beforehand under its name, so both read the same ones). Used by the
     launch files and the rostests:
       <include file="$(find adr_imitation)/launch/include/runtime_node.launch">
         <arg name="name" value="adr_sim"/> <arg name="executable" value="sim_node"/>
         <arg name="nodelet" value="SimNodelet"/> <arg name="use_nodelets" value="true"/>
       </include>
     `required` applies to the executable; a nodelet's loader stays up when its nodelet stops.
     `inline_callbacks` (default: use_nodelets) sets the node's ~inline_callbacks to true: in a
     manager, messages between the simulator and the server are then handled as function calls
     in the publisher's thread (docs/nodelets.md); false leaves the parameter as it is.
     `clear_params` deletes the node's private parameters before the launch sets its own, so
     nothing an earlier session left on the master (`rosparam set`, `dynparam set`) applies.
     A nodelet is loaded without a bond (the loader's no-bond option): under CPU load the bond's heartbeat
     between loader and manager can time out and the manager would unload a healthy nodelet
     ("Bond broken, exiting"). Stopping the launch still unloads it (the loader unloads on
     shutdown); only a loader killed with SIGKILL leaves it loaded. -->
<launch>
  <arg name="name"/>
  <arg name="executable"/>
  <arg name="nodelet"/>
  <arg name="use_nodelets" default="false"/>
  <arg name="manager" default="adr_nodelet_manager"/>
  <arg name="output" default="log"/>
  <arg name="required" default="false"/>
  <arg name="inline_callbacks" default="$(arg use_nodelets)"/>
  <arg name="clear_params" default="false"/>
  <param if="$(arg inline_callbacks)" name="$(arg name)/inline_callbacks" value="true"/>
  <node unless="$(arg use_nodelets)" pkg="adr_imitation" type="$(arg executable)"
        name="$(arg name)" output="$(arg output)" required="$(arg required)"
        clear_params="$(arg clear_params)"/>
  <node if="$(arg use_nodelets)" pkg="nodelet" type="nodelet" name="$(arg name)"
        output="$(arg output)" clear_params="$(arg clear_params)"
        args="load adr_imitation/$(arg nodelet) $(arg manager) --no-bond"/>
</launch>
