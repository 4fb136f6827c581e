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
     in the publisher's thread (docs/nodelets.md); false leaves the parameter as it is. -->
<launch>
  <arg name="name"/>
  <arg name="executable"/>
  <arg name="nodelet"/>
  <arg name="use_nodelets" default="false"/>
  <arg name="manager" default="adr_nodelet_manager"/>
  <arg name="output" default="log"/>
  <arg name="required" default="false"/>
  <arg name="inline_callbacks" default="$(arg use_nodelets)"/>
  <param if="$(arg inline_callbacks)" name="$(arg name)/inline_callbacks" value="true"/>
  <node unless="$(arg use_nodelets)" pkg="adr_imitation" type="$(arg executable)"
        name="$(arg name)" output="$(arg output)" required="$(arg required)"/>
  <node if="$(arg use_nodelets)" pkg="nodelet" type="nodelet" name="$(arg name)"
        output="$(arg output)" args="load adr_imitation/$(arg nodelet) $(arg manager)"/>
</launch>
